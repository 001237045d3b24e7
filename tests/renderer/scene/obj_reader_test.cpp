#include "scene/obj_reader.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tessera::detail {
namespace {

constexpr std::uint32_t kNo = Mesh::kNoNormals;

Mesh read_ok(std::string_view text) {
    auto mesh = read_obj(text);
    EXPECT_TRUE(mesh.has_value()) << (mesh ? "" : mesh.error().message) << "\nin: " << text;
    return mesh ? std::move(mesh).value() : Mesh{};
}

constexpr const char* kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST(ObjReader, ReadsVerticesAndFaces) {
    const Mesh m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1.5 -2e1\nf 1 2 3\n");
    EXPECT_TRUE(m.from_obj);
    ASSERT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.positions[2], (Vec3{0, 1.5, -20}));
    ASSERT_EQ(m.triangles.size(), 1u);
    EXPECT_EQ(m.triangles[0], (Index3{0, 1, 2}));
    EXPECT_TRUE(m.normals.empty());
    EXPECT_TRUE(m.normal_indices.empty());
}

TEST(ObjReader, EmptyTextIsAnEmptyMesh) {
    const Mesh m = read_ok("");
    EXPECT_TRUE(m.from_obj);
    EXPECT_TRUE(m.positions.empty());
    EXPECT_TRUE(m.triangles.empty());
}

TEST(ObjReader, SplitsFacesIntoFans) {
    const Mesh quad = read_ok(std::string(kSquare) + "f 1 2 3 4\n");
    EXPECT_EQ(quad.triangles, (std::vector<Index3>{{0, 1, 2}, {0, 2, 3}}));
    const Mesh pentagon = read_ok(std::string(kSquare) + "v 0.5 2 0\nf 1 2 3 5 4\n");
    EXPECT_EQ(pentagon.triangles, (std::vector<Index3>{{0, 1, 2}, {0, 2, 4}, {0, 4, 3}}));
}

TEST(ObjReader, NegativeIndicesCountBackFromTheLatestVertex) {
    const Mesh m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -1 -3 -2\n");
    EXPECT_EQ(m.triangles, (std::vector<Index3>{{0, 1, 2}, {3, 1, 2}}));
}

TEST(ObjReader, ReadsCornerForms) {
    const Mesh m = read_ok(std::string(kSquare) +
                           "vn 0 0 1\nvn 0 0 2\nvt 0 0\n"
                           "f 1//1 2//2 3//1\n"
                           "f 1/1/2 3/1/2 4/1/1\n"
                           "f 1/1 2/1 3/1\n");
    ASSERT_EQ(m.normals.size(), 2u);
    EXPECT_EQ(m.normals[1], (Vec3{0, 0, 2}));
    EXPECT_EQ(m.triangles.size(), 3u);
    EXPECT_EQ(m.normal_indices, (std::vector<Index3>{{0, 1, 0}, {1, 1, 0}, {kNo, kNo, kNo}}));
}

TEST(ObjReader, NegativeNormalIndices) {
    const Mesh m = read_ok(std::string(kSquare) + "vn 1 0 0\nvn 0 1 0\nf 1//-1 2//-2 3//-1\n");
    EXPECT_EQ(m.normal_indices, (std::vector<Index3>{{1, 0, 1}}));
}

TEST(ObjReader, TriangleWithACornerLackingANormalHasNone) {
    // The quad's first fan triangle has all its normals, the second lacks one.
    const Mesh m = read_ok(std::string(kSquare) + "vn 0 0 1\nf 1//1 2//1 3//1 4\n");
    EXPECT_EQ(m.normal_indices, (std::vector<Index3>{{0, 0, 0}, {kNo, kNo, kNo}}));
}

TEST(ObjReader, NormalsNoFaceUsesAreDropped) {
    const Mesh m = read_ok(std::string(kSquare) + "vn 0 0 1\nf 1 2 3\n");
    EXPECT_TRUE(m.normals.empty());
    EXPECT_TRUE(m.normal_indices.empty());
}

TEST(ObjReader, IgnoresCommentsAndOtherStatements) {
    const Mesh m = read_ok(
        "# a comment\n"
        "mtllib scene.mtl\n"
        "o thing\n"
        "g group\n"
        "s 1\n"
        "usemtl red\n"
        "v 0 0 0 # trailing comment\n"
        "v 1 0 0\n"
        "v 0 1 0\n"
        "vt 0.5 0.5\n"
        "vp 0.1 0.2\n"
        "l 1 2\n"
        "p 3\n"
        "   \n"
        "#f 1 2 3\n"
        "f 1 2 3\n");
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.triangles.size(), 1u);
}

TEST(ObjReader, AcceptsCrlfAndTabs) {
    const Mesh m = read_ok("v\t0 0 0\r\nv 1\t0 0\r\nv  0 1\t 0 \r\n\tf 1\t2 3\r\n");
    EXPECT_EQ(m.positions[1], (Vec3{1, 0, 0}));
    EXPECT_EQ(m.triangles.size(), 1u);
}

TEST(ObjReader, AcceptsExtraVertexNumbersAndOddSpellings) {
    // w, or vertex colours after the position; a leading '+'; a value too small for a double.
    const Mesh m = read_ok("v 0 0 0 1\nv +1 0 0 0.5 0.5 0.5\nv 1e-400 1. .5\nf 1 2 3");
    EXPECT_EQ(m.positions[1], (Vec3{1, 0, 0}));
    EXPECT_EQ(m.positions[2], (Vec3{0, 1, 0.5}));
}

TEST(ObjReader, ErrorsNameTheirLine) {
    struct Case {
        std::string text;
        int line;
        std::string message;
    };
    const std::string square(kSquare);  // lines 1 to 4
    const std::vector<Case> cases = {
        {square + "f 1 2\n", 5, "face has 2 corners; it needs at least 3"},
        {square + "f\n", 5, "face has 0 corners; it needs at least 3"},
        {square + "\n# gap\nf 1 2 0\n", 7, "face index 0 is invalid (indices start at 1)"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 0 0\nv 2 1 0\nv 3 0 0\nv 3 1 0\n"
         "f 1 2 9\n",
         9, "face index 9 is out of range (8 vertices)"},
        {square + "f -5 1 2\n", 5, "face index -5 is out of range (4 vertices)"},
        // A face may use only the vertices read before it.
        {"v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", 3, "face index 3 is out of range (2 vertices)"},
        {square + "f 1 2 99999999999999999999\n", 5,
         "face index 99999999999999999999 is out of range (4 vertices)"},
        {square + "f 1 2 x\n", 5, "face index \"x\" is not an integer"},
        {square + "f 1 2 3/\n", 5, "face corner \"3/\" is not v, v/vt, v//vn or v/vt/vn"},
        {square + "f 1 2 3//\n", 5, "face corner \"3//\" is not v, v/vt, v//vn or v/vt/vn"},
        {square + "f 1 2 3/a\n", 5, "texture index \"a\" is not an integer"},
        {square + "vn 0 0 1\nf 1//1 2//2 3//1\n", 6, "normal index 2 is out of range (1 normals)"},
        {square + "vn 0 0 1\nf 1//0 2//1 3//1\n", 6,
         "normal index 0 is invalid (indices start at 1)"},
        {square + "vn 0 0 1\nf 1//1/1 2//1 3//1\n", 6, "normal index \"1/1\" is not an integer"},
        {"v 0 0\n", 1, "vertex needs 3 coordinates"},
        {"v 0 0 0\nv 1 x 0\n", 2, "\"x\" is not a number"},
        {"v 0 0 0\nv 1 2 3abc\n", 2, "\"3abc\" is not a number"},
        {"v 0 inf 0\n", 1, "\"inf\" is not a finite number"},
        {"v nan 0 0\n", 1, "\"nan\" is not a finite number"},
        {"v 0 0 1e999\n", 1, "\"1e999\" is not a finite number"},
        {"v 0 0 0 w\n", 1, "\"w\" is not a number"},
        {"vn 0 0 0\n", 1, "normal has zero length"},
        {"vn 0 0\n", 1, "normal needs 3 coordinates"},
        {"vn 0 0 1 1\n", 1, "normal has more than 3 coordinates"},
        {"v 0 0 0\r\nv 1 0 0\r\nf 1 2\r\n", 3, "face has 2 corners; it needs at least 3"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.text);
        const auto m = read_obj(c.text);
        ASSERT_FALSE(m.has_value());
        EXPECT_EQ(m.error().line, c.line);
        EXPECT_EQ(m.error().message, c.message);
    }
}

TEST(ObjReader, ReadsAMillionTriangles) {
    // A grid of 708 x 708 squares, each a quad: 1,002,528 triangles.
    constexpr int kSide = 708;
    std::string text;
    text.reserve(40'000'000);
    for (int y = 0; y <= kSide; ++y) {
        for (int x = 0; x <= kSide; ++x) {
            text += "v " + std::to_string(x * 0.125) + " " + std::to_string(y * 0.25) + " 0.5\n";
        }
    }
    text += "vn 0 0 1\n";
    for (int y = 0; y < kSide; ++y) {
        for (int x = 0; x < kSide; ++x) {
            const int i = y * (kSide + 1) + x + 1;
            text += "f " + std::to_string(i) + "//1 " + std::to_string(i + 1) + "//1 " +
                    std::to_string(i + kSide + 2) + "//1 " + std::to_string(i + kSide + 1) +
                    "//1\n";
        }
    }
    const Mesh m = read_ok(text);
    EXPECT_EQ(m.triangles.size(), 2u * kSide * kSide);
    EXPECT_EQ(m.normal_indices.size(), m.triangles.size());
}

}  // namespace
}  // namespace tessera::detail
