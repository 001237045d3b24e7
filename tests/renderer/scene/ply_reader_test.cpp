// PLY into mesh arrays (scene/ply_reader.h, docs/scene-format.md "PLY"): ASCII and binary of
// both byte orders, what is skipped or repaired and counted, and errors that name their place.
#include "scene/ply_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "scene_files.h"
#include "tessera/validate.h"
#include "tessera/world.h"

namespace tessera::detail {
namespace {

constexpr std::uint32_t kNo = Mesh::kNoNormals;

struct Read {
    Mesh mesh;
    std::vector<SceneWarning> warnings;
};

Read read_ok(std::string_view bytes) {
    Read r;
    auto mesh = read_ply(bytes, r.warnings);
    EXPECT_TRUE(mesh.has_value()) << (mesh ? "" : mesh.error().message);
    if (mesh) r.mesh = std::move(mesh).value();
    return r;
}

PlyError read_error(std::string_view bytes) {
    std::vector<SceneWarning> warnings;
    auto mesh = read_ply(bytes, warnings);
    EXPECT_FALSE(mesh.has_value()) << "accepted";
    return mesh ? PlyError{} : mesh.error();
}

bool any_warning(const std::vector<SceneWarning>& warnings, std::string_view part) {
    return std::any_of(warnings.begin(), warnings.end(), [&](const SceneWarning& w) {
        return w.message.find(part) != std::string::npos;
    });
}

std::string warnings_text(const std::vector<SceneWarning>& warnings) {
    std::string all;
    for (const SceneWarning& w : warnings)
        all += w.message + "\n";
    return all;
}

// The unit cube of assimp's cube.ply: eight corners, six quads, each wound outward.
constexpr const char* kCubeVertices = "0 0 0\n0 0 1\n0 1 1\n0 1 0\n1 0 0\n1 0 1\n1 1 1\n1 1 0\n";
const std::uint32_t kCubeFaces[6][4] = {{0, 1, 2, 3}, {7, 6, 5, 4}, {0, 4, 5, 1},
                                        {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};

std::string ascii_cube() {
    std::string s =
        "ply\nformat ascii 1.0\ncomment a cube\nelement vertex 8\nproperty float x\n"
        "property float y\nproperty float z\nelement face 6\n"
        "property list uchar int vertex_indices\nend_header\n";
    s += kCubeVertices;
    for (const auto& f : kCubeFaces) {
        s += "4";
        for (const std::uint32_t v : f)
            s += " " + std::to_string(v);
        s += "\n";
    }
    return s;
}

// Binary data, value after value, in either byte order.
class Bytes {
  public:
    explicit Bytes(bool big) : big_(big) {}
    std::string text;

    template <class T>
    void put(T value) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, &value, sizeof(T));
        if (big_ == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
        text.append(reinterpret_cast<const char*>(b), sizeof(T));
    }

  private:
    bool big_;
};

// The cube in binary, with doubles for x y z, a skipped ushort property per vertex, ushort
// counts and uint indices.
std::string binary_cube(bool big) {
    Bytes b(big);
    b.text = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
             " 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double "
             "z\nproperty ushort quality\nelement face 6\n"
             "property list ushort uint vertex_indices\nend_header\n";
    const double corners[8][3] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0},
                                  {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}};
    for (const auto& c : corners) {
        for (const double x : c)
            b.put(x);
        b.put<std::uint16_t>(7);
    }
    for (const auto& f : kCubeFaces) {
        b.put<std::uint16_t>(4);
        for (const std::uint32_t v : f)
            b.put(v);
    }
    return b.text;
}

double area(const Mesh& m) {
    double sum = 0;
    for (const Index3& t : m.triangles) {
        const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        sum += 0.5 * length(cross(b - a, c - a));
    }
    return sum;
}

TEST(PlyReader, AsciiCubeQuadsBecomeTwelveTrianglesWoundAsTheFaces) {
    const Read r = read_ok(ascii_cube());
    ASSERT_EQ(r.mesh.positions.size(), 8u);
    EXPECT_EQ(r.mesh.positions[5], (Vec3{1, 0, 1}));
    ASSERT_EQ(r.mesh.triangles.size(), 12u);
    EXPECT_DOUBLE_EQ(area(r.mesh), 6.0);
    // Every triangle faces away from the cube's centre, as its quad does.
    for (const Index3& t : r.mesh.triangles) {
        const Vec3 &a = r.mesh.positions[t[0]], &b = r.mesh.positions[t[1]],
                   &c = r.mesh.positions[t[2]];
        EXPECT_GT(dot(cross(b - a, c - a), (a + b + c) / 3 - Vec3{0.5, 0.5, 0.5}), 0);
    }
    EXPECT_TRUE(r.mesh.normals.empty());
    EXPECT_TRUE(r.mesh.uvs.empty());
    EXPECT_TRUE(r.warnings.empty()) << warnings_text(r.warnings);
}

TEST(PlyReader, BinaryOfEitherByteOrderReadsAsTheAsciiFile) {
    const Read ascii = read_ok(ascii_cube());
    for (const bool big : {false, true}) {
        SCOPED_TRACE(big ? "big endian" : "little endian");
        const Read r = read_ok(binary_cube(big));
        EXPECT_EQ(r.mesh.positions, ascii.mesh.positions);
        EXPECT_EQ(r.mesh.triangles, ascii.mesh.triangles);
        ASSERT_EQ(r.warnings.size(), 1u) << warnings_text(r.warnings);
        EXPECT_NE(r.warnings[0].message.find("vertex properties skipped: quality"),
                  std::string::npos);
    }
}

TEST(PlyReader, NormalsAndTextureCoordinatesUnderAnyOfTheirNames) {
    for (const char* uv : {"s t", "u v", "texture_u texture_v", "texture_s texture_t"}) {
        SCOPED_TRACE(uv);
        const std::string u(uv, std::strchr(uv, ' ')), v(std::strchr(uv, ' ') + 1);
        const std::string text =
            "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float "
            "y\r\nproperty float z\r\nproperty float nx\r\nproperty float ny\r\nproperty float "
            "nz\r\nproperty float " +
            u + "\r\nproperty float " + v +
            "\r\nelement face 1\r\nproperty list uchar uint vertex_index\r\nend_header\r\n"
            "0 0 0 0 0 1 0 0\r\n1 0 0 0 0 2 1 0\r\n0 1 0 0 0 1 0 0.5\r\n3 0 1 2\r\n";
        const Read r = read_ok(text);
        ASSERT_EQ(r.mesh.triangles.size(), 1u);
        ASSERT_EQ(r.mesh.normals.size(), 3u);
        EXPECT_EQ(r.mesh.normals[1], (Vec3{0, 0, 2}));  // not necessarily unit, as in JSON
        EXPECT_TRUE(r.mesh.normal_indices.empty());     // one normal a position
        ASSERT_EQ(r.mesh.uvs.size(), 3u);
        EXPECT_EQ(r.mesh.uvs[2], (std::array<double, 2>{0, 0.5}));
        ASSERT_EQ(r.mesh.uv_indices.size(), 1u);
        EXPECT_EQ(r.mesh.uv_indices[0], (Index3{0, 1, 2}));
        EXPECT_TRUE(r.warnings.empty()) << warnings_text(r.warnings);
    }
}

TEST(PlyReader, AConcaveFaceIsSplitOnItsPlaneNotAsAFan) {
    // An arrowhead whose corner 0 is the notch: a fan from it would cover the notch twice.
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 1 0\n-2 -1 0\n0 3 0\n2 -1 0\n4 0 1 2 3\n";
    const Read r = read_ok(text);
    ASSERT_EQ(r.mesh.triangles.size(), 2u);
    // The arrowhead's area by the shoelace formula: 4.
    EXPECT_DOUBLE_EQ(area(r.mesh), 4.0);
}

TEST(PlyReader, OtherElementsAndPropertiesAreSkippedAndSaidSo) {
    const std::string text =
        "ply\nformat ascii 1.0\nobj_info scanned\nelement vertex 3\nproperty float x\n"
        "property uchar red\nproperty float y\nproperty float z\nproperty float nx\n"
        "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
        "property list uchar float texcoord\nelement edge 2\nproperty int vertex1\n"
        "property int vertex2\nend_header\n"
        "0 255 0 0 1\n1 0 0 0 1\n0 9 1 0 1\n"
        "3 3 0 1 2 6 0 0 1 0 0 1\n0 1\n1 2\n";
    const Read r = read_ok(text);
    EXPECT_EQ(r.mesh.positions[2], (Vec3{0, 1, 0}));
    EXPECT_EQ(r.mesh.triangles.size(), 1u);
    EXPECT_TRUE(r.mesh.normals.empty());  // nx alone is no normal
    ASSERT_EQ(r.warnings.size(), 3u) << warnings_text(r.warnings);
    EXPECT_TRUE(any_warning(r.warnings, "line 6: vertex properties skipped: red, nx"));
    EXPECT_TRUE(any_warning(r.warnings, "line 11: face properties skipped: flags, texcoord"));
    EXPECT_TRUE(any_warning(r.warnings, "line 14: element edge (2 of them) skipped"));
}

TEST(PlyReader, FacesOfFewerThanThreeCornersAreDroppedAndCounted) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n2 0 1\n3 0 1 2\n0\n1 2\n";
    const Read r = read_ok(text);
    EXPECT_EQ(r.mesh.triangles.size(), 1u);
    EXPECT_TRUE(
        any_warning(r.warnings, "3 faces of fewer than 3 corners dropped (the first: face 0)"))
        << warnings_text(r.warnings);
}

TEST(PlyReader, UnusableNormalsAndTextureCoordinatesAreLeftOffTheirTriangles) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
        "property float u\nproperty float v\n"
        "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0 0 1 0 0\n1 0 0 0 0 0 1 0\n0 1 0 0 0 1 nan 1\n1 1 0 0 0 1 1 1\n"
        "3 0 1 2\n3 2 3 0\n";
    const Read r = read_ok(text);
    ASSERT_EQ(r.mesh.triangles.size(), 2u);
    // Vertex 1's normal is zero: triangle 0 shades flat, triangle 1 keeps its normals.
    ASSERT_EQ(r.mesh.normals.size(), 3u);
    ASSERT_EQ(r.mesh.normal_indices.size(), 2u);
    EXPECT_EQ(r.mesh.normal_indices[0], (Index3{kNo, kNo, kNo}));
    EXPECT_EQ(r.mesh.normal_indices[1], (Index3{1, 2, 0}));
    // Vertex 2's u is not a number: both triangles use it, both untextured.
    EXPECT_EQ(r.mesh.uvs.size(), 3u);
    EXPECT_EQ(r.mesh.uv_indices[0], (Index3{kNo, kNo, kNo}));
    EXPECT_EQ(r.mesh.uv_indices[1], (Index3{kNo, kNo, kNo}));
    EXPECT_TRUE(any_warning(r.warnings,
                            "1 vertex normal of zero length or not finite (the first: "
                            "vertex 1): 1 triangle that use them shade"))
        << warnings_text(r.warnings);
    EXPECT_TRUE(any_warning(r.warnings,
                            "1 texture coordinate not finite (the first: vertex 2): "
                            "2 triangles"))
        << warnings_text(r.warnings);
    // What the reader hands on passes the scene format's rules and renders.
    Scene scene;
    scene.objects.push_back(r.mesh);
    EXPECT_FALSE(validate(scene).has_value());
}

TEST(PlyReader, VerticesNotFiniteAreLeftOutWithTheFacesThatUseThem) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
        "property float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\nnan nan nan\n1 0 0\n0 1 0\n1 inf 0\n3 0 2 3\n3 0 1 2\n4 0 2 4 3\n";
    const Read r = read_ok(text);
    ASSERT_EQ(r.mesh.positions.size(), 3u);
    EXPECT_EQ(r.mesh.positions[1], (Vec3{1, 0, 0}));  // vertex 2, numbered anew
    ASSERT_EQ(r.mesh.triangles.size(), 1u);
    EXPECT_EQ(r.mesh.triangles[0], (Index3{0, 1, 2}));
    EXPECT_TRUE(any_warning(r.warnings,
                            "2 vertices not finite left out (the first: vertex 1), "
                            "and 2 faces that use them"))
        << warnings_text(r.warnings);
}

TEST(PlyReader, AHeaderLineOfNoKeywordBeforeTheElementsIsAComment) {
    // Blender 2.47 wrote "Created by ..." without `comment` (assimp's Wuson.ply).
    std::string text = ascii_cube();
    text.insert(text.find("element"), "Created by Blender3D 247 - www.blender.org\n");
    const Read r = read_ok(text);
    EXPECT_EQ(r.mesh.triangles.size(), 12u);
    EXPECT_TRUE(any_warning(r.warnings, "line 4: 1 header line of no known keyword skipped"))
        << warnings_text(r.warnings);
}

TEST(PlyReader, PointsOnlyAndAnEmptyModelAreEmptyMeshesWithAWarning) {
    const Read points = read_ok(
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 1 1\n");
    EXPECT_EQ(points.mesh.positions.size(), 2u);
    EXPECT_TRUE(points.mesh.triangles.empty());
    EXPECT_TRUE(any_warning(points.warnings, "no face element"));
    const Read none = read_ok("ply\nformat binary_little_endian 1.0\nend_header\n");
    EXPECT_TRUE(none.mesh.positions.empty());
    EXPECT_TRUE(any_warning(none.warnings, "no vertex element"));
}

TEST(PlyReader, DataAfterTheLastElementIsIgnoredAndSaidSo) {
    const Read ascii = read_ok(ascii_cube() + "\n4 0 1 2 3\n9 9\n");
    EXPECT_EQ(ascii.mesh.triangles.size(), 12u);
    EXPECT_TRUE(any_warning(ascii.warnings, "line 26: 2 lines after the last element ignored"))
        << warnings_text(ascii.warnings);
    const std::string binary = binary_cube(false);
    const Read more = read_ok(binary + "xyz");
    EXPECT_TRUE(any_warning(more.warnings, "byte " + std::to_string(binary.size()) +
                                               ": 3 bytes after the last element ignored"))
        << warnings_text(more.warnings);
}

TEST(PlyReader, HeaderErrorsNameTheirLine) {
    struct Case {
        std::string text, message;
        int line;
    };
    const std::string start = "ply\nformat ascii 1.0\n";
    const Case cases[] = {
        {"", "line 1: the file is empty, not PLY", 1},
        {"solid cube\n", "line 1: not a PLY file (its first line must be 'ply')", 1},
        {"ply\nformat ascii 2.0\n", "line 2: format: version '2.0' is not supported (only 1.0)", 2},
        {"ply\nformat utf8 1.0\n", "line 2: format: unknown format 'utf8'", 2},
        {"ply\nelement vertex 1\n", "line 2: element before the format line", 2},
        {start + "element vertex many\n",
         "line 3: element vertex: count 'many' is not a whole number", 3},
        {start + "property float x\n", "line 3: property before any element", 3},
        {start + "element vertex 1\nproperty float3 x\n",
         "line 4: property x: unknown type 'float3'", 4},
        {start + "element face 1\nproperty list float int vertex_indices\n",
         "line 4: property vertex_indices: a list's count type must be an integer type", 4},
        {start + "element vertex 1\nproperty float x\nproperty float x\n",
         "line 5: property x: given twice in element vertex (line 4)", 5},
        {start + "element vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
         "line 3: element vertex has no property z", 3},
        {start + "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 0\nproperty list uchar float vertex_indices\nend_header\n",
         "line 8: property vertex_indices must be a list of an integer type", 8},
        {start + "element face 1\nproperty int flags\nend_header\n",
         "line 3: element face has no vertex_indices list", 3},
        {start + "element vertex 1\nproperty float x\nelements face 1\n",
         "line 5: unknown header line 'elements'", 5},
        {start + "element vertex 1\nproperty float x\n", "line 4: the file ends in the header", 4},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.text);
        const PlyError e = read_error(c.text);
        EXPECT_EQ(e.message.substr(0, c.message.size()), c.message) << e.message;
        EXPECT_EQ(e.line, c.line);
        EXPECT_EQ(e.offset, -1);
    }
}

TEST(PlyReader, AsciiDataErrorsNameTheLineAndTheElement) {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    struct Case {
        std::string data, message;
    };
    const Case cases[] = {
        // A wrong count: the file has fewer elements than its header says.
        {"0 0 0\n1 0 0\n", "line 11: the file ends after 2 of 3 vertex elements"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
         "line 13: face 0: vertex_indices: index 3 is out of range (3 vertices)"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
         "line 13: face 0: vertex_indices: index -1 is out of range (3 vertices)"},
        {"0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
         "line 11: vertex 1: y: expected a number of type float, found 'zero'"},
        {"0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 11: vertex 1: z: the line ends"},
        {"0 0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
         "line 10: vertex 0: more values than its 3 properties"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n",
         "line 13: face 0: vertex_indices: expected an integer of type int, found '1.5'"},
        {"0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
         "line 13: face 0: vertex_indices: expected an integer of type uchar, found '300'"},
        {"0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "line 13: face 0: vertex_indices: the line ends"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.data);
        const PlyError e = read_error(head + c.data);
        EXPECT_EQ(e.message, c.message);
        EXPECT_EQ(e.line, std::stoi(c.message.substr(5)));
    }
}

TEST(PlyReader, BinaryDataErrorsNameTheByteAndTheElement) {
    const std::string cube = binary_cube(false);
    const std::size_t data = cube.find("end_header\n") + 11;
    const std::size_t vertex = 3 * 8 + 2;  // three doubles and the ushort
    // Truncated inside vertex 5, at its y.
    const std::string cut = cube.substr(0, data + 5 * vertex + 8 + 3);
    PlyError e = read_error(cut);
    EXPECT_EQ(e.line, 0);
    EXPECT_EQ(e.offset, static_cast<std::int64_t>(data + 5 * vertex + 8));
    EXPECT_EQ(e.message,
              "byte " + std::to_string(e.offset) + ": vertex 5: y: the file ends (3 bytes left)");
    // Truncated between elements: a wrong count.
    e = read_error(cube.substr(0, data + 8 * vertex));
    EXPECT_EQ(e.message, "byte " + std::to_string(data + 8 * vertex) +
                             ": the file ends after 0 of 6 face elements");
    // An index out of range in face 2, its third corner.
    std::string bad = cube;
    const std::size_t corner = data + 8 * vertex + 2 * (2 + 16) + 2 + 2 * 4;
    const std::uint32_t big = 8;
    std::memcpy(bad.data() + corner, &big, 4);
    e = read_error(bad);
    EXPECT_EQ(e.offset, static_cast<std::int64_t>(corner));
    EXPECT_EQ(e.message, "byte " + std::to_string(corner) +
                             ": face 2: vertex_indices: index 8 is out of range (8 vertices)");
}

TEST(PlyReader, AHugeCountInTheHeaderIsAnErrorNotAnAllocation) {
    const std::string text =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0123456789";
    const std::size_t z = text.size() - 2;  // vertex 0's x and y read, two bytes of its z
    const PlyError e = read_error(text);
    EXPECT_EQ(e.message,
              "byte " + std::to_string(z) + ": vertex 0: z: the file ends (2 bytes left)");
}

// assimp's PLY test models (Debian package assimp-testmodels): each reads, or is refused
// with its place named; the cubes and Wuson with their known shape.
TEST(PlyReader, AssimpTestModels) {
    const std::filesystem::path folder = "/usr/share/assimp/models/PLY";
    if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << folder << " absent";
    struct Known {
        const char* name;
        std::size_t positions, triangles;  // what a correct reader finds
        const char* warning;               // a part of one of its warnings, or of its error
    };
    // issue623.ply gives its vertices a vertex_indices list that no line holds: refused.
    const Known known[] = {
        {"cube.ply", 8, 12, nullptr},
        {"cube_binary.ply", 8, 12, nullptr},
        {"cube_uv.ply", 24, 12, nullptr},
        {"float-color.ply", 3, 1, "vertex properties skipped: red, green, blue, alpha"},
        {"points.ply", 4, 0, "no face element"},
        {"Wuson.ply", 11184, 3732, "header line of no known keyword"},
        // pond.0.ply is 69 bytes shorter than its header says (its vertex 714 on reads as
        // NaN and noise: bytes lost, as by a text-mode copy): refused where it ends.
        {"pond.0.ply", 0, 0, "vertex 70048: diffuse_red: the file ends"},
        {"issue623.ply", 0, 0, "line 13: vertex 0: vertex_indices: the line ends"},
    };
    int seen = 0;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
        if (entry.path().extension() != ".ply") continue;
        const std::string name = entry.path().filename().string();
        SCOPED_TRACE(name);
        std::vector<SceneWarning> warnings;
        auto mesh = read_ply(testing::read_file(entry.path().string()), warnings);
        const Known* k = nullptr;
        for (const Known& candidate : known) {
            if (name == candidate.name) k = &candidate;
        }
        if (!mesh) {
            // Refused: only with its place named.
            const PlyError& e = mesh.error();
            EXPECT_TRUE(e.message.rfind(e.line > 0 ? "line " : "byte ", 0) == 0) << e.message;
            EXPECT_TRUE(e.line > 0 || e.offset >= 0) << e.message;
            if (k) {
                ++seen;
                EXPECT_EQ(k->positions, 0u) << e.message;
                EXPECT_NE(e.message.find(k->warning), std::string::npos) << e.message;
            }
            continue;
        }
        Scene scene;
        scene.objects.push_back(*mesh);
        EXPECT_FALSE(validate(scene).has_value());
        if (!k) continue;
        ++seen;
        EXPECT_EQ(mesh->positions.size(), k->positions);
        EXPECT_EQ(mesh->triangles.size(), k->triangles);
        if (k->warning) {
            EXPECT_TRUE(any_warning(warnings, k->warning)) << warnings_text(warnings);
        } else {
            EXPECT_TRUE(warnings.empty()) << warnings_text(warnings);
        }
        if (name == "cube.ply" || name == "cube_binary.ply") {
            EXPECT_NEAR(area(*mesh), 6.0, 1e-9);
        }
        if (name == "Wuson.ply") {
            EXPECT_EQ(mesh->normals.size(), 11184u);
            EXPECT_EQ(mesh->uvs.size(), 11184u);
        }
    }
    EXPECT_EQ(seen, 8);
}

}  // namespace
}  // namespace tessera::detail
