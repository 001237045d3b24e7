// Every OBJ file of assimp's test models (Debian assimp-testmodels, OBJ/ and invalid/), as a
// mesh's `obj` text in a JSON scene: each renders, or is refused with a message naming its line;
// nothing crashes. The files' .mtl and images are not given (no SceneFiles): only the geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera {
namespace {

const std::filesystem::path kModels = "/usr/share/assimp/models";

std::string file_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

// `text` as a JSON string. Bytes that are not ASCII become \u00XX (Latin-1, the way a JSON
// writer would carry a file of unknown encoding), so that even binary files make valid JSON.
std::string json_string(const std::string& text) {
    std::string out = "\"";
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20 || c >= 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

// A small render of the OBJ text from `eye` toward `at`, lit from the eye, on a blue
// background.
std::string scene_json(const std::string& obj, const Vec3& eye, const Vec3& at, double fov,
                       const Vec3& up = {0, 1, 0}) {
    char head[800];
    std::snprintf(head, sizeof head,
                  R"({"image": {"width": 41, "height": 41},
  "camera": {"position": [%.17g, %.17g, %.17g], "look_at": [%.17g, %.17g, %.17g],
             "up": [%g, %g, %g], "fov": %g},
  "render": {"background": [0, 0, 1]},
  "lights": [{"type": "point", "position": [%.17g, %.17g, %.17g]}],
  "objects": [{"type": "mesh", "obj": )",
                  eye.x, eye.y, eye.z, at.x, at.y, at.z, up.x, up.y, up.z, fov, eye.x, eye.y,
                  eye.z);
    return head + json_string(obj) + "}]}";
}

std::vector<std::filesystem::path> obj_files(const std::filesystem::path& folder) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
        if (entry.path().extension() == ".obj") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

struct Outcome {
    bool rendered = false;
    std::string error;  // where refused
    Scene scene;
    WorldInfo info;
    Image image{1, 1};
};

// The OBJ text framed: first parsed for its bounds, then rendered from a three-quarter view.
Outcome render_obj(const std::string& obj) {
    Outcome out;
    auto first = parse_scene(scene_json(obj, {0, 0, -5}, {0, 0, 0}, 60));
    if (!first) {
        out.error = first.error().message;
        EXPECT_GT(first.error().line, 0) << out.error;
        EXPECT_TRUE(out.error.starts_with("/objects/0/obj: line " +
                                          std::to_string(first.error().line) + ": "))
            << out.error;
        return out;
    }
    const Mesh& mesh = std::get<Mesh>(first->objects.at(0));
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};
    if (!mesh.positions.empty()) lo = hi = mesh.positions[0];
    for (const Vec3& p : mesh.positions) {
        lo = min(lo, p);
        hi = max(hi, p);
    }
    const Vec3 centre = (lo + hi) / 2;
    const double size = std::max(length(hi - lo), 1e-3);
    auto framed =
        parse_valid_scene(scene_json(obj, centre + Vec3{1, 0.8, -1.2} * size, centre, 45));
    EXPECT_TRUE(framed) << framed.error().message;
    if (!framed) return out;
    const World world(*framed, 2);
    RenderOptions options;
    options.threads = 2;
    out.image = render(world, options).image;
    out.info = world.info();
    out.scene = std::move(*framed).release();
    out.rendered = true;
    return out;
}

bool has_warning(const Scene& scene, const std::string& part) {
    for (const SceneWarning& w : scene.warnings) {
        if (w.path == "/objects/0" && w.message.find(part) != std::string::npos) return true;
    }
    return false;
}

TEST(AssimpObj, EveryModelRendersOrIsRefusedWithItsLine) {
    if (!std::filesystem::is_directory(kModels / "OBJ")) {
        GTEST_SKIP() << kModels / "OBJ"
                     << " is absent (Debian package assimp-testmodels)";
    }
    int rendered = 0;
    for (const auto& path : obj_files(kModels / "OBJ")) {
        SCOPED_TRACE(path.string());
        const Outcome out = render_obj(file_text(path));
        if (out.rendered) ++rendered;
        std::printf("%-32s %s\n", path.filename().c_str(),
                    out.rendered ? (std::to_string(out.info.triangles) + " triangles, " +
                                    std::to_string(out.scene.warnings.size()) + " warnings")
                                       .c_str()
                                 : out.error.c_str());
    }
    // All of them but number_formats.obj, whose "3.1+e2" is no number (refused at its line 11).
    // box_UTF16BE.obj, carried in JSON as Latin-1, reads as words that are no statement: an
    // empty mesh, with warnings (from a file, its byte-order mark refuses it at line 1).
    EXPECT_EQ(rendered, static_cast<int>(obj_files(kModels / "OBJ").size()) - 1);
}

TEST(AssimpObj, InvalidModelsAreRefusedOrWarnedOf) {
    if (!std::filesystem::is_directory(kModels / "invalid")) {
        GTEST_SKIP() << kModels / "invalid"
                     << " is absent (Debian package assimp-testmodels)";
    }
    for (const auto& path : obj_files(kModels / "invalid")) {
        SCOPED_TRACE(path.string());
        const std::string text = file_text(path);
        const Outcome out = render_obj(text);
        if (text.empty()) {
            ASSERT_TRUE(out.rendered) << out.error;
            EXPECT_TRUE(has_warning(out.scene, "has no faces"));
        }
        std::printf("%-32s %s\n", path.filename().c_str(),
                    out.rendered ? "rendered" : out.error.c_str());
    }
    // malformed.obj's faces name vertices that do not exist.
    const Outcome malformed = render_obj(file_text(kModels / "invalid/malformed.obj"));
    EXPECT_FALSE(malformed.rendered);
    EXPECT_NE(malformed.error.find("out of range"), std::string::npos) << malformed.error;
}

TEST(AssimpObj, ConcavePolygonShowsTheBackgroundThroughItsHole) {
    const auto path = kModels / "OBJ/concave_polygon.obj";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
    // One face of 66 corners in the plane x = -1.146: a ring about (y, z) = (2.4, 2.348), radii
    // 0.686 to 0.743, with a bridge to its hole. Seen face-on, 0.9 either side of the centre.
    const Vec3 centre{-1.146, 2.4, 2.348};
    auto scene = parse_valid_scene(
        scene_json(file_text(path), centre + Vec3{-3, 0, 0}, centre, 33.3985, {0, 1, 0}));
    ASSERT_TRUE(scene) << scene.error().message;
    const World world(*scene, 2);
    RenderOptions options;
    options.threads = 2;
    const Image image = render(world, options).image;
    const Color blue{0, 0, 1};
    auto background = [&](int x, int y) {
        const Color c = image.at(x, y);
        return c.x == blue.x && c.y == blue.y && c.z == blue.z;
    };
    // 41 pixels over 1.8: the hole's centre and its inner part are background...
    EXPECT_TRUE(background(20, 20));
    for (const auto& [dx, dy] : {std::pair{8, 0}, {-8, 0}, {0, 8}, {0, -8}, {5, 5}})
        EXPECT_TRUE(background(20 + dx, 20 + dy)) << dx << ", " << dy;
    // ...the ring (0.714 from the centre: 16.3 pixels) is drawn, and beyond it is background.
    for (const auto& [dx, dy] : {std::pair{16, 0}, {-16, 0}, {0, 16}, {0, -16}})
        EXPECT_FALSE(background(20 + dx, 20 + dy)) << dx << ", " << dy;
    EXPECT_TRUE(background(1, 1));
    EXPECT_EQ(world.info().triangles + world.info().triangles_dropped, 64u);
}

TEST(AssimpObj, SpiderRendersWithItsZeroNormalReplaced) {
    const auto path = kModels / "OBJ/spider.obj";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
    const Outcome out = render_obj(file_text(path));
    ASSERT_TRUE(out.rendered) << out.error;
    EXPECT_GT(out.info.normals_replaced, 0u);
    EXPECT_TRUE(has_warning(out.scene, "line 1560: 1 normal (vn) of zero length"))
        << (out.scene.warnings.empty() ? "" : out.scene.warnings[0].message);
    // Something of the spider is in the picture.
    int drawn = 0;
    for (int y = 0; y < out.image.height(); ++y) {
        for (int x = 0; x < out.image.width(); ++x)
            drawn += out.image.at(x, y).z != 1 || out.image.at(x, y).x != 0;
    }
    EXPECT_GT(drawn, 50);
}

}  // namespace
}  // namespace tessera
