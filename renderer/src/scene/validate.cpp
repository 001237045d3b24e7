#include "tessera/validate.h"

#include <cmath>
#include <string>
#include <string_view>
#include <variant>

#include "core/polygon.h"
#include "scene/json_reader.h"

namespace tessera {
namespace {

using detail::pointer_append;
using detail::scene_error;
using Problem = std::optional<SceneError>;

// Paths are built only for the problem found, never for the millions of values that pass.

Problem finite(double x, std::string_view base, std::string_view key) {
    if (std::isfinite(x)) return std::nullopt;
    return scene_error(pointer_append(base, key), "must be a finite number");
}

Problem finite(const Vec3& v, std::string_view path) {
    for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(v[k])) {
            return scene_error(pointer_append(path, static_cast<std::size_t>(k)),
                               "must be a finite number");
        }
    }
    return std::nullopt;
}

Problem finite(const Vec3& v, std::string_view base, std::string_view key) {
    if (is_finite(v)) return std::nullopt;
    return finite(v, pointer_append(base, key));
}

Problem non_negative(double x, std::string_view base, std::string_view key) {
    if (auto p = finite(x, base, key)) return p;
    if (x >= 0) return std::nullopt;
    return scene_error(pointer_append(base, key), "must not be negative");
}

Problem positive(double x, std::string_view base, std::string_view key) {
    if (auto p = finite(x, base, key)) return p;
    if (x > 0) return std::nullopt;
    return scene_error(pointer_append(base, key), "must be greater than 0");
}

// A colour: finite and non-negative component by component.
Problem color(const Color& c, std::string_view base, std::string_view key) {
    if (auto p = finite(c, base, key)) return p;
    for (int k = 0; k < 3; ++k) {
        if (c[k] < 0) {
            return scene_error(
                pointer_append(pointer_append(base, key), static_cast<std::size_t>(k)),
                "must not be negative");
        }
    }
    return std::nullopt;
}

Problem nonzero(const Vec3& v, const std::string& path) {
    if (auto p = finite(v, path)) return p;
    if (v == Vec3{0, 0, 0}) return scene_error(path, "must not be zero");
    return std::nullopt;
}

// `v` at unit length, scaled first so that neither huge nor subnormal components overflow or
// vanish on the way. `v` is finite and non-zero.
Vec3 unit(const Vec3& v) {
    const Vec3 a = abs(v);
    return normalize(v / max_component(a));
}

// Two directions are parallel when the sine of the angle between them is below 1e-9.
bool parallel(const Vec3& a, const Vec3& b) {
    return length(cross(unit(a), unit(b))) < 1e-9;
}

Problem check_image(const ImageSpec& image) {
    if (image.width <= 0) return scene_error("/image/width", "must be greater than 0");
    if (image.height <= 0) return scene_error("/image/height", "must be greater than 0");
    return std::nullopt;
}

Problem check_camera(const CameraSpec& camera) {
    const std::string_view base = "/camera";
    if (auto p = finite(camera.position, base, "position")) return p;
    if (auto p = finite(camera.look_at, base, "look_at")) return p;
    if (auto p = finite(camera.up, base, "up")) return p;
    if (!(camera.fov > 0 && camera.fov < 180)) {
        return scene_error("/camera/fov", "must be greater than 0 and less than 180");
    }
    const Vec3 view = camera.look_at - camera.position;
    if (view == Vec3{0, 0, 0}) return scene_error("/camera/look_at", "must differ from position");
    if (!is_finite(view)) {
        return scene_error("/camera/look_at", "must be a finite distance from position");
    }
    if (camera.up == Vec3{0, 0, 0}) return scene_error("/camera/up", "must not be zero");
    if (parallel(view, camera.up)) {
        return scene_error("/camera/up", "must not be parallel to the view direction");
    }
    return std::nullopt;
}

Problem check_render(const RenderSettings& render) {
    const std::string_view base = "/render";
    if (render.max_depth < 0) return scene_error("/render/max_depth", "must not be negative");
    // The tracer recurses once per bounce; this bound keeps its stack a few hundred KiB.
    if (render.max_depth > kMaxDepth) {
        return scene_error("/render/max_depth", "must be at most " + std::to_string(kMaxDepth));
    }
    if (render.samples < 1) return scene_error("/render/samples", "must be at least 1");
    if (render.adaptive) {
        if (auto p = positive(render.adaptive->threshold, "/render/adaptive", "threshold"))
            return p;
        if (render.adaptive->max_samples < render.samples) {
            return scene_error("/render/adaptive/max_samples",
                               "must be at least samples (" + std::to_string(render.samples) + ")");
        }
    }
    if (auto p = color(render.background, base, "background")) return p;
    return non_negative(render.min_weight, base, "min_weight");
}

Problem check_material(const Material& m, std::string_view base) {
    if (auto p = color(m.color, base, "color")) return p;
    if (auto p = non_negative(m.diffuse, base, "diffuse")) return p;
    if (auto p = non_negative(m.specular, base, "specular")) return p;
    if (auto p = positive(m.shininess, base, "shininess")) return p;
    if (auto p = non_negative(m.reflectivity, base, "reflectivity")) return p;
    if (auto p = non_negative(m.transparency, base, "transparency")) return p;
    if (auto p = positive(m.ior, base, "ior")) return p;
    if (m.pattern) {
        const std::string pattern = pointer_append(base, "pattern");
        if (auto p = color(m.pattern->color, pattern, "color")) return p;
        if (auto p = positive(m.pattern->size, pattern, "size")) return p;
    }
    return std::nullopt;
}

Problem check_light(const PointLight& light, std::string_view base) {
    if (auto p = finite(light.position, base, "position")) return p;
    if (auto p = color(light.color, base, "color")) return p;
    return non_negative(light.intensity, base, "intensity");
}

Problem check_light(const RectLight& light, std::string_view base) {
    if (auto p = finite(light.corner, base, "corner")) return p;
    if (auto p = nonzero(light.edge_u, pointer_append(base, "edge_u"))) return p;
    if (auto p = nonzero(light.edge_v, pointer_append(base, "edge_v"))) return p;
    if (parallel(light.edge_u, light.edge_v)) {
        return scene_error(pointer_append(base, "edge_v"), "must not be parallel to edge_u");
    }
    if (auto p = color(light.color, base, "color")) return p;
    if (auto p = non_negative(light.intensity, base, "intensity")) return p;
    if (light.samples < 1)
        return scene_error(pointer_append(base, "samples"), "must be at least 1");
    if (light.adaptive && (*light.adaptive < 0 || *light.adaptive > kMaxLightAdaptive)) {
        return scene_error(pointer_append(base, "adaptive"),
                           "must be from 0 to " + std::to_string(kMaxLightAdaptive));
    }
    return std::nullopt;
}

// Checks every object for one scene, which names materials may refer to.
class ObjectChecker {
  public:
    explicit ObjectChecker(const Scene& scene) : scene_(scene) {}

    Problem operator()(const Sphere& s, const std::string& base) const {
        if (auto p = finite(s.center, base, "center")) return p;
        if (auto p = positive(s.radius, base, "radius")) return p;
        return material(s.material, base);
    }

    Problem operator()(const Plane& plane, const std::string& base) const {
        if (auto p = finite(plane.point, base, "point")) return p;
        if (auto p = nonzero(plane.normal, pointer_append(base, "normal"))) return p;
        return material(plane.material, base);
    }

    Problem operator()(const Polygon& polygon, const std::string& base) const {
        const std::string vertices = pointer_append(base, "vertices");
        // Finite first: the polygon checks sort by coordinate, which NaN would break.
        for (std::size_t i = 0; i < polygon.vertices.size(); ++i) {
            if (!is_finite(polygon.vertices[i])) {
                return finite(polygon.vertices[i], pointer_append(vertices, i));
            }
        }
        if (auto problem = detail::polygon_problem(polygon.vertices)) {
            const std::string path =
                problem->vertex >= 0
                    ? pointer_append(vertices, static_cast<std::size_t>(problem->vertex))
                    : vertices;
            return scene_error(path, problem->message);
        }
        return material(polygon.material, base);
    }

    Problem operator()(const Triangle& t, const std::string& base) const {
        const std::string vertices = pointer_append(base, "vertices");
        for (std::size_t i = 0; i < 3; ++i) {
            if (auto p = finite(t.vertices[i], pointer_append(vertices, i))) return p;
        }
        // Exactly zero: a sliver of any positive area is still a triangle the tracer can hit.
        const Vec3& a = t.vertices[0];
        if (cross(t.vertices[1] - a, t.vertices[2] - a) == Vec3{0, 0, 0}) {
            return scene_error(vertices, "must not be collinear");
        }
        if (t.normals) {
            const std::string normals = pointer_append(base, "normals");
            for (std::size_t i = 0; i < 3; ++i) {
                if (auto p = nonzero((*t.normals)[i], pointer_append(normals, i))) return p;
            }
        }
        return material(t.material, base);
    }

    Problem operator()(const Mesh& mesh, const std::string& base) const {
        if (auto p = mesh_geometry(mesh, base)) return p;
        if (auto p = transform(mesh.transform, pointer_append(base, "transform"))) return p;
        if (auto p = mesh_materials(mesh, base)) return p;
        return material(mesh.material, base);
    }

    // A material's texture must be one of the scene's images.
    Problem texture(const Material& m, const std::string& base) const {
        if (m.texture.empty() || scene_.textures.count(m.texture)) return std::nullopt;
        return scene_error(pointer_append(base, "texture"),
                           "unknown texture " + detail::json_string(m.texture));
    }

  private:
    Problem material(const MaterialRef& ref, const std::string& base) const {
        if (const auto* name = std::get_if<std::string>(&ref)) {
            if (scene_.materials.count(*name) == 0) {
                return scene_error(pointer_append(base, "material"),
                                   "unknown material " + detail::json_string(*name));
            }
        } else if (const auto* inline_material = std::get_if<Material>(&ref)) {
            const std::string at = pointer_append(base, "material");
            if (auto p = check_material(*inline_material, at)) return p;
            return texture(*inline_material, at);
        }
        return std::nullopt;
    }

    // The materials and texture coordinates an OBJ brings: consistent with its triangles
    // (the readers make them so; a Scene built in code may not be).
    Problem mesh_materials(const Mesh& mesh, const std::string& base) const {
        const std::string at = pointer_append(base, mesh.from_obj ? "obj" : "triangles");
        if (!mesh.materials.empty() && mesh.materials.size() != mesh.material_names.size()) {
            return scene_error(at, "must define a material for every usemtl name or none");
        }
        for (const Material& m : mesh.materials) {
            if (auto p = check_material(m, at)) return p;
            if (auto p = texture(m, at)) return p;
        }
        if (!mesh.triangle_materials.empty()) {
            if (mesh.triangle_materials.size() != mesh.triangles.size()) {
                return scene_error(at, "must name a material for every triangle or none");
            }
            for (const std::uint32_t index : mesh.triangle_materials) {
                if (index != Mesh::kNoMaterial && index >= mesh.material_names.size()) {
                    return scene_error(at, "has a material index out of range");
                }
            }
        }
        for (const auto& uv : mesh.uvs) {
            if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) {
                return scene_error(at, "has a texture coordinate that is not finite");
            }
        }
        if (!mesh.uv_indices.empty()) {
            if (mesh.uv_indices.size() != mesh.triangles.size()) {
                return scene_error(at, "must give texture coordinates for every triangle or none");
            }
            for (const Index3& t : mesh.uv_indices) {
                for (const std::uint32_t index : t) {
                    if (index != Mesh::kNoNormals && index >= mesh.uvs.size()) {
                        return scene_error(at, "has a texture coordinate index out of range");
                    }
                }
            }
        }
        return std::nullopt;
    }

    // Linear in the size of the mesh. An OBJ mesh has no JSON for its arrays, so its problems
    // point at the obj text (read_obj has already refused what it can).
    static Problem mesh_geometry(const Mesh& mesh, const std::string& base) {
        const std::string obj = pointer_append(base, "obj");
        auto at = [&](std::string_view key, std::size_t i) {
            return mesh.from_obj ? obj : pointer_append(pointer_append(base, key), i);
        };
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            if (!is_finite(mesh.positions[i])) {
                return mesh.from_obj ? scene_error(obj, "has a vertex that is not finite")
                                     : finite(mesh.positions[i], at("positions", i));
            }
        }
        const std::size_t positions = mesh.positions.size();
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            for (std::size_t k = 0; k < 3; ++k) {
                const std::uint32_t index = mesh.triangles[t][k];
                if (index < positions) continue;
                const std::string range = "index " + std::to_string(index) + " is out of range (" +
                                          std::to_string(positions) + " positions)";
                if (mesh.from_obj) {
                    return scene_error(obj, "triangle " + std::to_string(t) + ": " + range);
                }
                return scene_error(pointer_append(at("triangles", t), k), range);
            }
        }
        for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
            const Vec3& n = mesh.normals[i];
            if (!is_finite(n)) {
                return mesh.from_obj ? scene_error(obj, "has a normal that is not finite")
                                     : finite(n, at("normals", i));
            }
            // The OBJ reader keeps an unusable vn as zero and warns: its triangles shade flat.
            if (n == Vec3{0, 0, 0} && !mesh.from_obj) {
                return scene_error(at("normals", i), "must not be zero");
            }
        }
        const std::string normals = mesh.from_obj ? obj : pointer_append(base, "normals");
        if (mesh.normal_indices.empty()) {
            if (!mesh.normals.empty() && mesh.normals.size() != positions) {
                return scene_error(normals, "must have one normal per position (" +
                                                std::to_string(positions) + " positions, " +
                                                std::to_string(mesh.normals.size()) + " normals)");
            }
            return std::nullopt;
        }
        if (mesh.normal_indices.size() != mesh.triangles.size()) {
            return scene_error(normals, "must give normal indices for every triangle or none");
        }
        for (std::size_t t = 0; t < mesh.normal_indices.size(); ++t) {
            for (const std::uint32_t index : mesh.normal_indices[t]) {
                if (index == Mesh::kNoNormals || index < mesh.normals.size()) continue;
                return scene_error(normals, "triangle " + std::to_string(t) + ": normal index " +
                                                std::to_string(index) + " is out of range (" +
                                                std::to_string(mesh.normals.size()) + " normals)");
            }
        }
        return std::nullopt;
    }

    static Problem transform(const MeshTransform& t, const std::string& base) {
        const std::string scale = pointer_append(base, "scale");
        if (auto p = finite(t.scale, scale)) return p;
        // The JSON said either one number or three; equal components point at the whole.
        const bool uniform = t.scale.x == t.scale.y && t.scale.y == t.scale.z;
        for (std::size_t k = 0; k < 3; ++k) {
            if (t.scale[static_cast<int>(k)] != 0) continue;
            return scene_error(uniform ? scale : pointer_append(scale, k), "must not be zero");
        }
        if (auto p = finite(t.rotate, base, "rotate")) return p;
        return finite(t.translate, base, "translate");
    }

    const Scene& scene_;
};

}  // namespace

std::optional<SceneError> validate(const Scene& scene) {
    if (auto p = check_image(scene.image)) return p;
    if (auto p = check_camera(scene.camera)) return p;
    if (auto p = check_render(scene.render)) return p;
    if (auto p = color(scene.ambient, "", "ambient")) return p;
    for (const auto& [path, t] : scene.textures) {
        if (t.width < 1 || t.height < 1 ||
            t.rgb.size() != static_cast<std::size_t>(t.width) * t.height * 3) {
            return scene_error(
                "", "texture " + detail::json_string(path) + " must have width * height * 3 bytes");
        }
    }
    const ObjectChecker check(scene);
    for (const auto& [name, material] : scene.materials) {
        if (auto p = check_material(material, pointer_append("/materials", name))) return p;
        if (auto p = check.texture(material, pointer_append("/materials", name))) return p;
    }
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const std::string base = pointer_append("/lights", i);
        const auto p = std::visit([&](const auto& light) { return check_light(light, base); },
                                  scene.lights[i]);
        if (p) return p;
    }
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const std::string base = pointer_append("/objects", i);
        const auto p =
            std::visit([&](const auto& object) { return check(object, base); }, scene.objects[i]);
        if (p) return p;
    }
    return std::nullopt;
}

Expected<ValidScene, SceneError> validated(Scene&& scene) {
    if (auto problem = validate(scene)) return Unexpected{*std::move(problem)};
    return ValidScene(std::move(scene));
}

}  // namespace tessera
