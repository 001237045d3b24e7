#include "tessera/client/quick_look.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <variant>

namespace tessera::client {
namespace {

using nlohmann::ordered_json;

// Values for a person to edit: six significant digits (the framing needs no more).
double tidy(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    const double out = std::strtod(text, nullptr);
    return out == 0 ? 0 : out;  // no -0
}

ordered_json vec(const Vec3& v) {
    return ordered_json::array({tidy(v.x), tidy(v.y), tidy(v.z)});
}

// A round checker size near `length`: 1, 2 or 5 times a power of ten.
double round_size(double length) {
    const double decade = std::pow(10.0, std::floor(std::log10(length)));
    const double m = length / decade;
    return tidy((m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * decade);
}

// dump(2) with each array of numbers on one line ("[0, 1, 0]"), as a person writes them.
std::string compact_arrays(const std::string& text) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const std::size_t end = text[i] == '[' ? text.find(']', i) : std::string::npos;
        const bool flat = end != std::string::npos && text.find_first_of("[{\"", i + 1) > end;
        if (!flat) {
            out += text[i];
            continue;
        }
        out += '[';
        bool space = false;
        for (std::size_t k = i + 1; k < end; ++k) {
            const char c = text[k];
            if (c == ' ' || c == '\n') {
                space = true;
                continue;
            }
            if (space && out.back() != '[') out += ' ';
            space = false;
            out += c;
        }
        out += ']';
        i = end;
    }
    return out;
}

}  // namespace

bool is_model_path(std::string_view path) {
    std::string lower(path.substr(
        path.find_last_of("./") == std::string_view::npos ? path.size() : path.find_last_of("./")));
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return lower == ".obj" || lower == ".ply" || lower == ".stl" || lower == ".gltf" ||
           lower == ".glb";
}

std::string model_only_scene_json(std::string_view file) {
    // A plane first, as in the framed scene, so that the mesh is /objects/1 in both and an
    // error or warning names the same place as in the scene `tessera scene` writes.
    return ordered_json{
        {"objects", {{{"type", "plane"}}, {{"type", "mesh"}, {"file", std::string(file)}}}}}
        .dump();
}

std::optional<Bounds> mesh_bounds(const Scene& scene) {
    std::optional<Bounds> box;
    for (const Object& object : scene.objects) {
        const auto* mesh = std::get_if<Mesh>(&object);
        if (mesh == nullptr) continue;
        for (const Index3& t : mesh->triangles) {
            for (const std::uint32_t i : t) {
                if (i >= mesh->positions.size()) continue;
                const Vec3& p = mesh->positions[i];
                if (!box) box = Bounds{p, p};
                for (int k = 0; k < 3; ++k) {
                    box->min[k] = std::min(box->min[k], p[k]);
                    box->max[k] = std::max(box->max[k], p[k]);
                }
            }
        }
    }
    return box;
}

std::string framed_scene_json(const Bounds& b, std::string_view file) {
    const Vec3 centre{(b.min.x + b.max.x) / 2, (b.min.y + b.max.y) / 2, (b.min.z + b.max.z) / 2};
    const Vec3 size = b.max - b.min;
    double radius = std::sqrt(size.x * size.x + size.y * size.y + size.z * size.z) / 2;
    if (!(radius > 0) || !std::isfinite(radius)) radius = 1;  // a point, or one flat triangle
    // 35 degrees round from +z toward +x, 25 up: (cos 25 sin 35, sin 25, cos 25 cos 35).
    const Vec3 view{0.519837, 0.422618, 0.742404};
    // The bounding sphere seen under a 40 degree field would need r / sin 20; a box fills
    // less of its sphere, so a little nearer.
    const double distance = 1.05 * radius / 0.342020;
    const Vec3 eye = centre + view * distance;
    // The key light: high on the camera's left, four radii out, so that the shadow falls
    // on the floor to the right, in view.
    const Vec3 key = centre + Vec3{-0.75, 0.85, 0.3} * (4 * radius);
    const double floor_y = b.min.y;
    ordered_json scene;
    scene["image"] = {{"width", 800}, {"height", 600}};
    scene["camera"] = {
        {"position", vec(eye)}, {"look_at", vec(centre)}, {"up", {0, 1, 0}}, {"fov", 40}};
    scene["render"] = {{"samples", 4}, {"background", {0.32, 0.36, 0.42}}};
    scene["ambient"] = {0.12, 0.12, 0.12};
    scene["materials"] = {{"floor",
                           {{"color", {0.75, 0.75, 0.75}},
                            {"pattern",
                             {{"type", "checker"},
                              {"color", {0.55, 0.55, 0.55}},
                              {"size", round_size(radius / 2)}}}}}};
    scene["lights"] = {{{"type", "point"}, {"position", vec(key)}, {"intensity", 0.9}}};
    scene["objects"] = {{{"type", "plane"},
                         {"point", vec({centre.x, floor_y, centre.z})},
                         {"normal", {0, 1, 0}},
                         {"material", "floor"}},
                        {{"type", "mesh"}, {"file", std::string(file)}}};
    return compact_arrays(scene.dump(2)) + "\n";
}

}  // namespace tessera::client
