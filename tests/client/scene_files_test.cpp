// A scene that names files, on its way to servers (docs/http-api.md "Files"): sent with them
// as multipart to real servers (in-process, on port 0), the image the model inline gives, the
// id over the scene and its files as documented; the files read from disk as the reader asks
// for them; and the quick look's framing of a model's bounds.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "local_server.h"
#include "tessera/client/disk_files.h"
#include "tessera/client/distributed.h"
#include "tessera/client/quick_look.h"
#include "tessera/client/scene_id.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

using nlohmann::json;

const std::string kObj =
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\n"
    "f 1 2 3 4\nf 1 5 2\nf 2 5 3\nf 3 5 4\nf 4 5 1\n";

std::string scene_with(const json& mesh) {
    return json{{"image", {{"width", 40}, {"height", 30}}},
                {"camera", {{"position", {2, 2, 4}}, {"look_at", {0, 0.5, 0}}}},
                {"lights", {{{"type", "point"}, {"position", {-3, 5, 3}}}}},
                {"objects", {{{"type", "plane"}}, mesh}}}
        .dump();
}

const std::string kByFile = scene_with({{"type", "mesh"}, {"file", "models/pyramid.obj"}});
const std::string kInline = scene_with({{"type", "mesh"}, {"obj", kObj}});

std::vector<std::uint8_t> local_inline() {
    const Scene s = parse_scene(kInline).value();
    return encode(render(World(s), RenderOptions{}).image, ImageFormat::png, s.render.transfer);
}

DistributedOptions over(std::vector<std::string> urls) {
    DistributedOptions o;
    o.servers = std::move(urls);
    o.tile_size = 16;
    o.retries = 1;
    return o;
}

TEST(SceneFiles, ASceneWithFilesRendersOverServersAsTheModelInline) {
    LocalServer a, b;
    const SceneFileParts files{{"models/pyramid.obj", kObj}};
    const auto r = render_distributed(kByFile, files, over({a.url(), b.url()}));
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local_inline());
    EXPECT_EQ(r->scene_id, scene_id(kByFile, files));
    for (const ServerReport& s : r->servers) {
        EXPECT_EQ(s.uploads, 1) << s.url;
        EXPECT_GT(s.upload_bytes, kByFile.size() + kObj.size()) << s.url;  // the file went too
    }
    // Without its file the servers refuse the scene, naming the path.
    const auto missing = render_distributed(kByFile, over({a.url()}));
    ASSERT_FALSE(missing.has_value());
    EXPECT_TRUE(missing.error().invalid_scene);
    EXPECT_NE(missing.error().message.find("models/pyramid.obj"), std::string::npos)
        << missing.error().message;
}

TEST(SceneFiles, AServerThatKeepsNothingGetsTheFilesWithEveryTile) {
    LocalServer tiny(1);  // a budget of one byte: no scene is kept
    const SceneFileParts files{{"models/pyramid.obj", kObj}};
    const auto r = render_distributed(kByFile, files, over({tiny.url()}));
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local_inline());
}

TEST(SceneFiles, TheIdIsTheDocumentedHashOfTheSceneAndItsFilesInNameOrder) {
    // Without files: the SHA-256 of the text, as before.
    EXPECT_EQ(scene_id("abc", {}), scene_id("abc"));
    // With: the netstrings after the tag, files in name order, computed here by hand.
    const std::string expected =
        scene_id(std::string("tessera-scene-files/1\n") + "5:scene," + "3:a/b,2:xy," + "1:c,0:,");
    EXPECT_EQ(scene_id("scene", {{"c", ""}, {"a/b", "xy"}}), expected);
    // Every byte counts: a name, a file, the split between them.
    EXPECT_NE(scene_id("scene", {{"a/b", "xy"}}), scene_id("scene", {{"a/b", "xz"}}));
    EXPECT_NE(scene_id("scene", {{"ab", "c"}}), scene_id("scene", {{"a", "bc"}}));
    EXPECT_NE(scene_id("scene", {{"a", ""}}), scene_id("scene"));
}

TEST(SceneFiles, DiskFilesReadWhatTheSceneAsksForBesideIt) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("tessera-scene-files-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir / "models");
    std::ofstream(dir / "models" / "pyramid.obj", std::ios::binary) << kObj;
    std::ofstream(dir / "unrelated.txt") << "not read";
    DiskFiles disk(dir.string());
    const auto scene = parse_valid_scene(kByFile, 1, disk.files());
    ASSERT_TRUE(scene.has_value()) << scene.error().message;
    EXPECT_EQ(disk.read(), (SceneFileParts{{"models/pyramid.obj", kObj}}));
    // A file that is not there: the reader's error names it.
    DiskFiles empty((dir / "models").string());
    const auto missing = parse_valid_scene(kByFile, 1, empty.files());
    ASSERT_FALSE(missing.has_value());
    EXPECT_NE(missing.error().message.find("models/pyramid.obj"), std::string::npos);
    EXPECT_TRUE(empty.read().empty());
    EXPECT_TRUE(may_name_files(kByFile));
    EXPECT_FALSE(may_name_files(kInline));
    // A key spelled with an escape is still a key ("\u0066ile" is "file"), and its file read.
    std::string escaped = kByFile;
    escaped.replace(escaped.find("\"file\""), 6, "\"\\u0066ile\"");
    EXPECT_TRUE(may_name_files(escaped));
    DiskFiles escaped_disk(dir.string());
    ASSERT_TRUE(parse_valid_scene(escaped, 1, escaped_disk.files()).has_value());
    EXPECT_EQ(escaped_disk.read(), (SceneFileParts{{"models/pyramid.obj", kObj}}));
    // A FIFO (or a device) by that name is not read: it would never end.
    const auto fifo_dir = dir / "fifo";
    std::filesystem::create_directories(fifo_dir / "models");
    ASSERT_EQ(::mkfifo((fifo_dir / "models" / "pyramid.obj").c_str(), 0600), 0);
    DiskFiles fifo(fifo_dir.string());
    EXPECT_FALSE(parse_valid_scene(kByFile, 1, fifo.files()).has_value());
    EXPECT_TRUE(fifo.read().empty());
    std::filesystem::remove_all(dir);
    EXPECT_EQ(folder_of_scene("a/b/scene.json"), "a/b/");
    EXPECT_EQ(folder_of_scene("scene.json"), "");
}

TEST(QuickLook, TheFramedSceneLooksAtTheBoxFromTheFrontRightAboveWithAFloorUnderIt) {
    const Bounds box{{-1, 2, -3}, {3, 4, 1}};  // centre (1, 3, -1)
    const std::string text = framed_scene_json(box, "models/m.obj");
    const json scene = json::parse(text);
    EXPECT_EQ(scene["camera"]["look_at"], json({1, 3, -1}));
    const auto eye = scene["camera"]["position"];
    EXPECT_GT(eye[0].get<double>(), 1);   // right of the centre
    EXPECT_GT(eye[1].get<double>(), 3);   // above it
    EXPECT_GT(eye[2].get<double>(), -1);  // in front (+z)
    // Outside the box's bounding sphere, and not so far that the model is a speck.
    const double dx = eye[0].get<double>() - 1, dy = eye[1].get<double>() - 3,
                 dz = eye[2].get<double>() + 1;
    const double distance = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double radius = std::sqrt(16 + 4 + 16) / 2;
    EXPECT_GT(distance, radius);
    EXPECT_LT(distance, 5 * radius);
    ASSERT_EQ(scene["objects"].size(), 2u);
    EXPECT_EQ(scene["objects"][0]["type"], "plane");
    EXPECT_EQ(scene["objects"][0]["point"][1], 2);  // at the box's bottom
    EXPECT_EQ(scene["objects"][1], json({{"type", "mesh"}, {"file", "models/m.obj"}}));
    EXPECT_EQ(scene["lights"].size(), 1u);
    EXPECT_GT(scene["lights"][0]["position"][1].get<double>(), 4);  // above the model
    // A valid scene as it is (the mesh's file given).
    const auto parsed = parse_valid_scene(text, 1, [](const std::string& p) {
        return p == "models/m.obj" ? std::optional<std::string>(kObj) : std::nullopt;
    });
    EXPECT_TRUE(parsed.has_value()) << parsed.error().message;
}

TEST(QuickLook, BoundsAreThoseOfTheTrianglesCorners) {
    const Scene s = parse_scene(kInline).value();
    const auto box = mesh_bounds(s);
    ASSERT_TRUE(box);
    EXPECT_EQ(box->min, (Vec3{-1, 0, -1}));
    EXPECT_EQ(box->max, (Vec3{1, 1.5, 1}));
    EXPECT_FALSE(mesh_bounds(parse_scene("{\"objects\": []}").value()));
    EXPECT_TRUE(is_model_path("a/Spider.OBJ"));
    EXPECT_TRUE(is_model_path("bunny.ply"));
    EXPECT_FALSE(is_model_path("scene.json"));
    EXPECT_FALSE(is_model_path("obj"));
}

}  // namespace
}  // namespace tessera::client
