// Meshes by file, their MTL materials and textures: paths, errors, the MTL mapping, texture
// lookups against known texels, and the textured model rendered.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "scene/mtl_reader.h"
#include "scene/relative_path.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"
#include "world/world_data.h"

namespace tessera {
namespace {

// SceneFiles over a map of path -> bytes; counts what was asked.
struct MapFiles {
    std::map<std::string, std::string> files;
    std::map<std::string, int> asked;
    SceneFiles get() {
        return [this](const std::string& path) -> std::optional<std::string> {
            ++asked[path];
            const auto it = files.find(path);
            if (it == files.end()) return std::nullopt;
            return it->second;
        };
    }
};

// A 2 x 2 texture of four sRGB colours, top row first: red-ish, green-ish; blue-ish, grey.
Rgb8Image four_texels() {
    return {2, 2, {200, 10, 30, 20, 180, 40, 5, 60, 250, 128, 128, 128}};
}

std::string png_of(const Rgb8Image& image) {
    const auto bytes = encode_png(image, 1);
    return {bytes.begin(), bytes.end()};
}

// The sRGB formula, in double: what a texel's linear value must be.
double linear_of(int code) {
    const double c = code / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

Color texel_linear(const Rgb8Image& image, int x, int y) {
    const std::uint8_t* p = &image.rgb[(static_cast<std::size_t>(y) * image.width + x) * 3];
    return {linear_of(p[0]), linear_of(p[1]), linear_of(p[2])};
}

void expect_near(const Color& got, const Color& want, double tolerance, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tolerance) << what;
    EXPECT_NEAR(got.y, want.y, tolerance) << what;
    EXPECT_NEAR(got.z, want.z, tolerance) << what;
}

// A quad at z = 0 from (-1, -1) to (1, 1), facing +z, with vt at its corners.
const std::string kQuadObj =
    "mtllib quad.mtl\n"
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl textured\n"
    "f 1/1 2/2 3/3 4/4\n";

// Seen from (0, 0, 1) with a 90-degree field: the quad fills the image exactly, and pixel
// centres of an N x N image fall at u, v = (i + 1/2) / N.
std::string quad_scene(int size, const std::string& mesh) {
    return R"({"image": {"width": )" + std::to_string(size) + R"(, "height": )" +
           std::to_string(size) +
           R"(}, "camera": {"position": [0, 0, 1], "look_at": [0, 0, 0], "fov": 90},
              "render": {"transfer": "linear"}, "ambient": [1, 1, 1],
              "objects": [)" +
           mesh + "]}";
}

Expected<ValidScene, SceneError> parse(const std::string& json, MapFiles& files) {
    return parse_valid_scene(json, 1, files.get());
}

// ---- paths ----

TEST(ScenePaths, RefusesAbsoluteAndParentParts) {
    EXPECT_FALSE(detail::refused_scene_path("models/spider.obj"));
    EXPECT_FALSE(detail::refused_scene_path("./a//b.obj"));
    EXPECT_EQ(detail::scene_path("./a//b.obj"), "a/b.obj");
    for (const char* bad : {"/etc/passwd", "../x.obj", "a/../../x.obj", "a/..", "C:\\x.obj",
                            "\\\\host\\x.obj", "", "a\\..\\b.obj"}) {
        EXPECT_TRUE(detail::refused_scene_path(bad)) << bad;
    }
}

TEST(ScenePaths, ReferencesResolveInsideTheScenesFolder) {
    EXPECT_EQ(detail::resolve_reference("models/", ".\\tex.jpg"), "models/tex.jpg");
    EXPECT_EQ(detail::resolve_reference("models/", "../textures/a.png"), "textures/a.png");
    EXPECT_EQ(detail::resolve_reference("", "a.mtl"), "a.mtl");
    EXPECT_FALSE(detail::resolve_reference("models/", "../../a.png"));
    EXPECT_FALSE(detail::resolve_reference("models/", "C:\\Users\\me\\a.png"));
    EXPECT_FALSE(detail::resolve_reference("models/", "/tmp/a.png"));
}

// ---- files by path ----

TEST(MeshFile, ReadsTheObjItNames) {
    MapFiles files;
    files.files["models/quad.obj"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    auto scene = parse(R"({"objects": [{"type": "mesh", "file": "./models/quad.obj"}]})", files);
    ASSERT_TRUE(scene) << scene.error().message;
    const auto& mesh = std::get<Mesh>(scene->scene().objects[0]);
    EXPECT_EQ(mesh.positions.size(), 3u);
    EXPECT_EQ(mesh.triangles.size(), 1u);
    EXPECT_EQ(files.asked["models/quad.obj"], 1);
}

TEST(MeshFile, RefusedPathsNameTheirPointer) {
    MapFiles files;
    files.files["x.obj"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    for (const char* path : {"/x.obj", "../x.obj", "a/../x.obj", "C:\\\\x.obj"}) {
        const std::string json =
            std::string(R"({"objects": [{"type": "sphere", "center": [0,0,0], "radius": 1},
            {"type": "mesh", "file": ")") +
            path + "\"}]}";
        auto scene = parse(json, files);
        ASSERT_FALSE(scene) << path;
        EXPECT_EQ(scene.error().code, ErrorCode::invalid_scene);
        EXPECT_EQ(scene.error().path, "/objects/1/file") << path;
    }
    EXPECT_TRUE(files.asked.empty()) << "a refused path is never asked for";
}

TEST(MeshFile, MissingFileNamesThePathAndPointer) {
    MapFiles files;
    auto scene = parse(R"({"objects": [{"type": "mesh", "file": "models/spider.obj"}]})", files);
    ASSERT_FALSE(scene);
    EXPECT_EQ(scene.error().path, "/objects/0/file");
    EXPECT_NE(scene.error().message.find("models/spider.obj"), std::string::npos)
        << scene.error().message;
    // With no files at all (a plain parse_scene), the same error.
    auto plain = parse_scene(R"({"objects": [{"type": "mesh", "file": "models/spider.obj"}]})");
    ASSERT_FALSE(plain);
    EXPECT_EQ(plain.error().path, "/objects/0/file");
}

TEST(MeshFile, ExtensionChoosesTheReaderAndErrorsNameTheLine) {
    MapFiles files;
    files.files["a.stl"] = "solid";
    files.files["bad.OBJ"] = "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    auto stl = parse(R"({"objects": [{"type": "mesh", "file": "a.stl"}]})", files);
    ASSERT_FALSE(stl);
    EXPECT_NE(stl.error().message.find("unknown mesh format"), std::string::npos);
    auto bad = parse(R"({"objects": [{"type": "mesh", "file": "bad.OBJ"}]})", files);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().path, "/objects/0/file");
    EXPECT_EQ(bad.error().line, 3);
    EXPECT_NE(bad.error().message.find("bad.OBJ line 3"), std::string::npos) << bad.error().message;
}

TEST(MeshFile, PlyFilesAreReadByTheirExtension) {
    MapFiles files;
    files.files["scan.PLY"] =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    files.files["broken.ply"] = "ply\nformat ascii 1.0\nelement vertex 1\nbogus\n";
    auto scene = parse(R"({"objects": [{"type": "mesh", "file": "scan.PLY"}]})", files);
    ASSERT_TRUE(scene) << scene.error().message;
    EXPECT_EQ(std::get<Mesh>(scene->scene().objects[0]).triangles.size(), 1u);
    auto broken = parse(R"({"objects": [{"type": "mesh", "file": "broken.ply"}]})", files);
    ASSERT_FALSE(broken);
    EXPECT_EQ(broken.error().path, "/objects/0/file");
    EXPECT_NE(broken.error().message.find("broken.ply"), std::string::npos);
}

TEST(MeshFile, OneSourceOfTriangles) {
    MapFiles files;
    auto both =
        parse(R"({"objects": [{"type": "mesh", "file": "a.obj", "obj": "v 0 0 0"}]})", files);
    ASSERT_FALSE(both);
    EXPECT_EQ(both.error().path, "/objects/0");
}

// ---- MTL ----

TEST(MtlReader, MapsEachStatement) {
    auto lib = detail::read_mtl(
        "# comment\n"
        "newmtl plain\nKd 0.5 0.25 1\nKs 0.3 0.3 0.6\nNs 20\nillum 2\n"
        "newmtl dull\nKd 0.7\nKs 1 1 1\nillum 1\n"
        "newmtl mirror\nKs 0.9 0.9 0.9\nillum 3\n"
        "newmtl glass\nKs 0.1 0.1 0.1\nd 0.2\nNi 1.5\nillum 7\n"
        "newmtl dissolved\nd 0.25\nNi 1.5\nillum 2\n"
        "newmtl tr_only\nTr 0.4\n"
        "newmtl both\nd 1\nTr 0.5\n"
        "newmtl textured\nKd 1 1 1\nmap_Kd -s 2 2 1 -clamp on tex\\stone 1.png\n");
    ASSERT_TRUE(lib) << lib.error().message;
    ASSERT_EQ(lib->materials.size(), 8u);
    const auto& plain = lib->materials[0].material;
    EXPECT_EQ(lib->materials[0].name, "plain");
    EXPECT_EQ(plain.color, (Color{0.5, 0.25, 1}));
    EXPECT_EQ(plain.diffuse, 1);
    EXPECT_DOUBLE_EQ(plain.specular, 0.4);  // the mean of Ks
    EXPECT_EQ(plain.shininess, 20);
    EXPECT_EQ(plain.reflectivity, 0);
    EXPECT_EQ(plain.transparency, 0);
    const auto& dull = lib->materials[1].material;
    EXPECT_EQ(dull.color, (Color{0.7, 0.7, 0.7}));
    EXPECT_EQ(dull.specular, 0) << "illum 1 has no highlights";
    const auto& mirror = lib->materials[2].material;
    EXPECT_DOUBLE_EQ(mirror.reflectivity, 0.9);
    EXPECT_EQ(mirror.ior, 1);
    const auto& glass = lib->materials[3].material;
    EXPECT_DOUBLE_EQ(glass.transparency, 0.8);
    EXPECT_DOUBLE_EQ(glass.diffuse, 0.2);
    EXPECT_EQ(glass.ior, 1.5) << "illum 7 refracts";
    EXPECT_DOUBLE_EQ(glass.reflectivity, 0.1);
    const auto& dissolved = lib->materials[4].material;
    EXPECT_DOUBLE_EQ(dissolved.transparency, 0.75);
    EXPECT_EQ(dissolved.ior, 1) << "illum 2 dissolves, without refraction";
    EXPECT_DOUBLE_EQ(lib->materials[5].material.transparency, 0.4) << "Tr is 1 - d";
    EXPECT_EQ(lib->materials[6].material.transparency, 0) << "d wins over Tr";
    ASSERT_EQ(lib->notes.size(), 1u);
    EXPECT_NE(lib->notes[0].find("d wins"), std::string::npos) << lib->notes[0];
    EXPECT_EQ(lib->materials[7].map_kd, "tex\\stone 1.png");
    EXPECT_EQ(lib->ignored.at("map_Kd -s"), 1);
    EXPECT_EQ(lib->ignored.at("map_Kd -clamp"), 1);
}

TEST(MtlReader, CountsWhatItDoesNotUse) {
    auto lib = detail::read_mtl(
        "newmtl a\nKa 0.2 0.2 0.2\nKe 0 0 0\nmap_Bump b.png\nKa 1 1 1\nfrobnicate 3\n");
    ASSERT_TRUE(lib);
    EXPECT_EQ(lib->ignored.at("Ka"), 2);
    EXPECT_EQ(lib->ignored.at("Ke"), 1);
    EXPECT_EQ(lib->ignored.at("map_Bump"), 1);
    EXPECT_EQ(lib->ignored.at("frobnicate"), 1);
}

// Blender's unnamed material (assimp's empty_mat.mtl): read and counted, not an error; no
// usemtl can select it (a bare usemtl names no material).
TEST(MtlReader, AnUnnamedMaterialIsCountedNotRefused) {
    auto lib = detail::read_mtl("newmtl \nKd 0.8 0.8 0.8\nnewmtl b\nKd 1 0 0\n");
    ASSERT_TRUE(lib) << lib.error().message;
    EXPECT_EQ(lib->ignored.at("newmtl without a name"), 1);
    ASSERT_EQ(lib->materials.size(), 2u);
    EXPECT_EQ(lib->materials[1].name, "b");
    EXPECT_FALSE(detail::read_mtl("newmtl \nKd 1 x 1\n"));  // its statements still checked
}

TEST(MtlReader, ErrorsNameTheLine) {
    const std::pair<const char*, int> cases[] = {
        {"newmtl a\nKd 1 x 1\n", 2}, {"newmtl a\nKd -1 0 0\n", 2}, {"newmtl a\n\nd 1.5\n", 3},
        {"newmtl a\nNs\n", 2},       {"newmtl a\nillum 2.5\n", 2}, {"newmtl a\nmap_Kd\n", 2},
        {"newmtl a\nKd 1 1\n", 2},
    };
    for (const auto& [text, line] : cases) {
        auto lib = detail::read_mtl(text);
        ASSERT_FALSE(lib) << text;
        EXPECT_EQ(lib.error().line, line) << text;
    }
}

TEST(MeshFile, MaterialsComeFromTheMtllibBesideTheObj) {
    MapFiles files;
    files.files["models/quad.obj"] = kQuadObj;
    files.files["models/quad.mtl"] =
        "newmtl textured\nKd 0.5 0.5 0.5\nKa 0.1 0.1 0.1\nmap_Kd .\\tex\\four.png\n";
    files.files["models/tex/four.png"] = png_of(four_texels());
    auto scene = parse(quad_scene(2, R"({"type": "mesh", "file": "models/quad.obj"})"), files);
    ASSERT_TRUE(scene) << scene.error().message;
    const Scene& s = scene->scene();
    const auto& mesh = std::get<Mesh>(s.objects[0]);
    ASSERT_EQ(mesh.materials.size(), 1u);
    EXPECT_EQ(mesh.materials[0].color, (Color{0.5, 0.5, 0.5}));
    EXPECT_EQ(mesh.materials[0].texture, "models/tex/four.png");
    ASSERT_EQ(s.textures.count("models/tex/four.png"), 1u);
    EXPECT_EQ(s.textures.at("models/tex/four.png").width, 2);
    // Ka, unused, is counted in one warning naming the file, on the mesh's pointer.
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_EQ(s.warnings[0].path, "/objects/0");
    EXPECT_NE(s.warnings[0].message.find("models/quad.mtl"), std::string::npos);
    EXPECT_NE(s.warnings[0].message.find("Ka x1"), std::string::npos) << s.warnings[0].message;

    // Rendered: each pixel shows its texel times Kd, in linear light.
    const World world(*scene, 1);
    EXPECT_GE(world.info().bytes, sizeof(float) * 12 + sizeof(detail::WorldTexture));
    const RenderResult r = render(world, {.threads = 1});
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x) {
            expect_near(r.image.at(x, y), 0.5 * texel_linear(four_texels(), x, y), 1e-6,
                        "pixel " + std::to_string(x) + "," + std::to_string(y));
        }
    }
}

TEST(MeshFile, JsonMaterialOverridesTheFiles) {
    MapFiles files;
    files.files["models/quad.obj"] = kQuadObj;
    files.files["models/quad.mtl"] = "newmtl textured\nKd 0.5 0.5 0.5\nmap_Kd four.png\n";
    files.files["models/four.png"] = png_of(four_texels());
    auto scene = parse(quad_scene(2, R"({"type": "mesh", "file": "models/quad.obj",
                                         "material": {"color": [0.25, 0.5, 1]}})"),
                       files);
    ASSERT_TRUE(scene) << scene.error().message;
    const RenderResult r = render(World(*scene, 1), {.threads = 1});
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x)
            expect_near(r.image.at(x, y), Color{0.25, 0.5, 1}, 1e-12, "pixel");
    }
}

TEST(MeshFile, MissingMtllibAndTextureAreWarningsAndRenderGrey) {
    MapFiles files;
    files.files["quad.obj"] = kQuadObj;
    auto scene = parse(quad_scene(2, R"({"type": "mesh", "file": "quad.obj"})"), files);
    ASSERT_TRUE(scene) << scene.error().message;
    const Scene& s = scene->scene();
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_NE(s.warnings[0].message.find("mtllib quad.mtl not found"), std::string::npos)
        << s.warnings[0].message;
    EXPECT_NE(s.warnings[1].message.find("usemtl"), std::string::npos) << s.warnings[1].message;
    EXPECT_TRUE(std::get<Mesh>(s.objects[0]).materials.empty());
    const RenderResult r = render(World(*scene, 1), {.threads = 1});
    expect_near(r.image.at(0, 0), Color{1, 1, 1}, 1e-12, "the default material");

    files.files["quad.mtl"] = "newmtl textured\nKd 0.5 0.5 0.5\nmap_Kd gone.png\n";
    auto no_texture = parse(quad_scene(2, R"({"type": "mesh", "file": "quad.obj"})"), files);
    ASSERT_TRUE(no_texture) << no_texture.error().message;
    ASSERT_EQ(no_texture->scene().warnings.size(), 1u);
    EXPECT_NE(no_texture->scene().warnings[0].message.find("gone.png not found"),
              std::string::npos);
    EXPECT_TRUE(no_texture->scene().textures.empty());
}

TEST(MeshFile, MalformedMtlIsAnErrorNamingItsLine) {
    MapFiles files;
    files.files["m/quad.obj"] = kQuadObj;
    files.files["m/quad.mtl"] = "newmtl textured\nKd 0.5 oops 0.5\n";
    auto scene = parse(R"({"objects": [{"type": "mesh", "file": "m/quad.obj"}]})", files);
    ASSERT_FALSE(scene);
    EXPECT_EQ(scene.error().path, "/objects/0/file");
    EXPECT_EQ(scene.error().line, 2);
    EXPECT_NE(scene.error().message.find("m/quad.mtl line 2"), std::string::npos)
        << scene.error().message;
}

TEST(MeshFile, PerTriangleMaterialsReachTheWorld) {
    MapFiles files;
    files.files["two.mtl"] = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
    const std::string obj =
        "mtllib two.mtl\\nv -1 -1 0\\nv 1 -1 0\\nv 1 1 0\\nv -1 1 0\\n"
        "usemtl red\\nf 1 2 3\\nusemtl blue\\nf 1 3 4\\n";
    auto scene = parse(quad_scene(2, R"({"type": "mesh", "obj": ")" + obj + "\"}"), files);
    ASSERT_TRUE(scene) << scene.error().message;
    const RenderResult r = render(World(*scene, 1), {.threads = 1});
    // The diagonal from (-1, -1) to (1, 1): below it red (pixel 1,1), above it blue (0,0).
    expect_near(r.image.at(1, 1), Color{1, 0, 0}, 1e-12, "red");
    expect_near(r.image.at(0, 0), Color{0, 0, 1}, 1e-12, "blue");
}

TEST(MeshFile, ScenesBuiltInCodeAreCheckedToo) {
    // A World is the gate for a Scene from anywhere: its textures and OBJ materials must agree.
    Scene s;
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    m.material_names = {"a"};
    m.triangle_materials = {1};  // out of range
    m.materials = {Material{}};
    s.objects.push_back(m);
    EXPECT_THROW(World(s, 1), SceneException);
    std::get<Mesh>(s.objects[0]).triangle_materials = {0};
    std::get<Mesh>(s.objects[0]).materials[0].texture = "nowhere.png";
    EXPECT_THROW(World(s, 1), SceneException);
    s.textures["nowhere.png"] = Texture{1, 1, {1, 2}};  // too few bytes
    EXPECT_THROW(World(s, 1), SceneException);
    s.textures["nowhere.png"].rgb.push_back(3);
    EXPECT_NO_THROW(World(s, 1));
}

TEST(MeshFile, TextureCoordinatesAreKeptOnlyWhereATextureUsesThem) {
    MapFiles files;
    files.files["four.png"] = png_of(four_texels());
    const std::string obj =
        "v -1 -1 0\\nv 1 -1 0\\nv 1 1 0\\nvt 0 0\\nvt 1 0\\nvt 1 1\\nf 1/1 2/2 3/3\\n";
    auto plain = parse(quad_scene(2, R"({"type": "mesh", "obj": ")" + obj + "\"}"), files);
    ASSERT_TRUE(plain) << plain.error().message;
    const World untextured(*plain, 1);
    EXPECT_TRUE(untextured.data().uvs.empty());
    EXPECT_TRUE(untextured.data().triangle_uvs.empty());
    EXPECT_TRUE(untextured.data().material_texture.empty());
    auto textured = parse(quad_scene(2, R"({"type": "mesh", "obj": ")" + obj +
                                            R"(", "material": {"texture": "four.png"}})"),
                          files);
    ASSERT_TRUE(textured) << textured.error().message;
    const World world(*textured, 1);
    EXPECT_EQ(world.data().uvs.size(), 3u);
    EXPECT_EQ(world.data().triangle_uvs.size(), 1u);
    EXPECT_GT(world.info().bytes, untextured.info().bytes + 12 * sizeof(float));
}

// ---- textures ----

TEST(Texture, LookupsMatchKnownTexels) {
    MapFiles files;
    files.files["four.png"] = png_of(four_texels());
    auto scene = parse(R"({"objects": [], "materials": {"t": {"texture": "four.png"}}})", files);
    ASSERT_TRUE(scene) << scene.error().message;
    const World world(*scene, 1);
    ASSERT_EQ(world.data().textures.size(), 1u);
    const detail::WorldTexture& t = world.data().textures[0];
    const Rgb8Image image = four_texels();
    // Texel centres give their texel exactly (v = 0 is the bottom row).
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x) {
            const Color want = texel_linear(image, x, y);
            const Color got = t.at(0.25 + 0.5 * x, 0.75 - 0.5 * y);
            EXPECT_EQ(got, t.texel(x, y));
            expect_near(got, want, 1e-7, "texel");  // float storage
        }
    }
    // Midway between two texel centres: their mean in linear light, not in sRGB codes.
    const Color mid = t.at(0.5, 0.75);
    expect_near(mid, 0.5 * (t.texel(0, 0) + t.texel(1, 0)), 1e-15, "midpoint");
    EXPECT_GT(std::fabs(mid.x - linear_of((200 + 20) / 2)), 0.01);
    // The centre of all four; a quarter of the way; and the repeat beyond [0, 1].
    expect_near(t.at(0.5, 0.5),
                0.25 * (t.texel(0, 0) + t.texel(1, 0) + t.texel(0, 1) + t.texel(1, 1)), 1e-15,
                "centre");
    expect_near(t.at(0.375, 0.75), 0.75 * t.texel(0, 0) + 0.25 * t.texel(1, 0), 1e-15, "quarter");
    EXPECT_EQ(t.at(1.25, 0.75), t.at(0.25, 0.75));
    EXPECT_EQ(t.at(-0.75, -0.25), t.at(0.25, 0.75));
    // Half a texel past the last column is midway back to the first (it repeats).
    expect_near(t.at(1.0, 0.75), 0.5 * (t.texel(0, 0) + t.texel(1, 0)), 1e-15, "wrap");
    EXPECT_GT(world.info().bytes, 12u * sizeof(float));
}

TEST(Texture, RenderedQuadShowsBilinearMixes) {
    MapFiles files;
    files.files["four.png"] = png_of(four_texels());
    const std::string obj =
        "v -1 -1 0\\nv 1 -1 0\\nv 1 1 0\\nv -1 1 0\\nvt 0 0\\nvt 1 0\\nvt 1 1\\nvt 0 1\\n"
        "f 1/1 2/2 3/3 4/4\\n";
    const std::string mesh =
        R"({"type": "mesh", "obj": ")" + obj + R"(", "material": {"texture": "four.png"}})";
    auto scene = parse(quad_scene(3, mesh), files);
    ASSERT_TRUE(scene) << scene.error().message;
    const World world(*scene, 1);
    const detail::WorldTexture& t = world.data().textures[0];
    const RenderResult r = render(world, {.threads = 1});
    // Pixel centres at u, v = 1/6, 1/2, 5/6: the middle one is the mean of all four texels;
    // the top middle one the mean of the top two, a third of the way toward the bottom ones.
    expect_near(r.image.at(1, 1),
                0.25 * (t.texel(0, 0) + t.texel(1, 0) + t.texel(0, 1) + t.texel(1, 1)), 1e-6,
                "centre");
    expect_near(r.image.at(1, 0),
                (5.0 / 6) * 0.5 * (t.texel(0, 0) + t.texel(1, 0)) +
                    (1.0 / 6) * 0.5 * (t.texel(0, 1) + t.texel(1, 1)),
                1e-6, "top middle");
}

TEST(Texture, MirroredMeshesMirrorTheirTexture) {
    // A negative scale swaps each triangle's winding; its texture coordinates go with it.
    MapFiles files;
    files.files["four.png"] = png_of(four_texels());
    const std::string obj =
        "v -1 -1 0\\nv 1 -1 0\\nv 1 1 0\\nv -1 1 0\\nvt 0 0\\nvt 1 0\\nvt 1 1\\nvt 0 1\\n"
        "f 1/1 2/2 3/3 4/4\\n";
    auto scene = parse(quad_scene(2, R"({"type": "mesh", "obj": ")" + obj +
                                         R"(", "transform": {"scale": [-1, 1, 1]},
                                         "material": {"texture": "four.png"}})"),
                       files);
    ASSERT_TRUE(scene) << scene.error().message;
    const RenderResult r = render(World(*scene, 1), {.threads = 1});
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x) {
            expect_near(r.image.at(x, y), texel_linear(four_texels(), 1 - x, y), 1e-6,
                        "mirrored pixel " + std::to_string(x) + "," + std::to_string(y));
        }
    }
}

TEST(Texture, JsonTextureErrorsNameTheirPointer) {
    MapFiles files;
    files.files["junk.png"] = "not an image";
    for (const char* path : {"gone.png", "junk.png", "../x.png", "/x.png"}) {
        auto scene =
            parse(std::string(R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1,
                                 "material": {"texture": ")") +
                      path + "\"}}]}",
                  files);
        ASSERT_FALSE(scene) << path;
        EXPECT_EQ(scene.error().path, "/objects/0/material/texture") << path;
    }
}

TEST(Texture, WithoutTextureCoordinatesTheColourAloneAndAWarning) {
    MapFiles files;
    files.files["four.png"] = png_of(four_texels());
    auto scene = parse(quad_scene(2, R"({"type": "sphere", "center": [0, 0, -6], "radius": 5,
                                        "material": {"texture": "four.png", "color": [0.5, 0.5, 0.5]}})"),
                       files);
    ASSERT_TRUE(scene) << scene.error().message;
    ASSERT_EQ(scene->scene().warnings.size(), 1u);
    EXPECT_EQ(scene->scene().warnings[0].path, "/objects/0");
    const RenderResult r = render(World(*scene, 1), {.threads = 1});
    expect_near(r.image.at(0, 0), Color{0.5, 0.5, 0.5}, 1e-12, "untextured");
}

}  // namespace
}  // namespace tessera
