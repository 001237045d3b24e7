#include "scene/obj_reader.h"

#include "core/polygon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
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

TEST(ObjReader, FaceWithACornerLackingANormalHasNone) {
    // Normals go by face, whatever triangles the face is split into: one corner without a
    // normal makes the whole face flat (and then no normal is used at all).
    const Mesh m =
        read_ok(std::string(kSquare) + "vn 0 0 1\nf 1//1 2//1 3//1 4\nf 1//1 2//1 3//1\n");
    EXPECT_EQ(m.normal_indices, (std::vector<Index3>{{kNo, kNo, kNo}, {kNo, kNo, kNo}, {0, 0, 0}}));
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

TEST(ObjReader, SkipsAUtf8ByteOrderMarkAndRefusesUtf16) {
    EXPECT_EQ(read_ok("\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").triangles.size(), 1u);
    for (const std::string bom : {"\xFE\xFF", "\xFF\xFE"}) {
        const auto m = read_obj(bom + std::string("\0v\0 \0\x31", 6));
        ASSERT_FALSE(m.has_value());
        EXPECT_EQ(m.error().line, 1);
        EXPECT_NE(m.error().message.find("UTF-16"), std::string::npos);
    }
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
        {square + "vt 0 0\nf 1/1 2/1 3/2\n", 6,
         "texture index 2 is out of range (1 texture coordinates)"},
        {square + "f 1/1 2/1 3/1\n", 5, "texture index 1 is out of range (0 texture coordinates)"},
        {square + "vt 0 0\nf 1/-2 2/1 3/1\n", 6,
         "texture index -2 is out of range (1 texture coordinates)"},
        {"vt\n", 1, "texture coordinate needs at least 1 number"},
        {"vt 0 0 0 0\n", 1, "texture coordinate has more than 3 numbers"},
        {"vt 0 nan\n", 1, "\"nan\" is not a finite number"},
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

// The OBJ text of one face over `points` (x, y) at z = 0, then turned onto the plane whose
// axes are `u` and `v` (so that every projection is met), as "f 1 2 ... n".
std::string face_text(const std::vector<std::array<double, 2>>& points, const Vec3& u = {1, 0, 0},
                      const Vec3& v = {0, 1, 0}) {
    std::string text;
    for (const auto& p : points) {
        const Vec3 q = u * p[0] + v * p[1] + Vec3{0.25, -0.5, 2};
        text += "v " + std::to_string(q.x) + " " + std::to_string(q.y) + " " + std::to_string(q.z) +
                "\n";
    }
    text += "f";
    for (std::size_t i = 1; i <= points.size(); ++i)
        text += " " + std::to_string(i);
    return text + "\n";
}

double cross2(const std::array<double, 2>& a, const std::array<double, 2>& b,
              const std::array<double, 2>& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// Checks that the face's triangles tile `points` (the face's corners in its own 2D coordinates,
// counter-clockwise): n - 2 of them, none wound backwards, their areas summing to the face's,
// and a grid of points inside the face covered exactly once, points outside not at all.
// `at` are the mesh's positions in those coordinates (the corners, unless a face repeats one).
void expect_tiles(const std::vector<std::array<double, 2>>& points, const Mesh& m,
                  std::vector<std::array<double, 2>> at = {}) {
    const std::size_t n = points.size();
    if (at.empty()) at = points;
    ASSERT_EQ(m.triangles.size(), n - 2);
    double area = 0, sum = 0;
    for (std::size_t i = 0; i < n; ++i)
        area += cross2({0, 0}, points[i], points[(i + 1) % n]) / 2;
    for (const Index3& t : m.triangles) {
        const double a = cross2(at[t[0]], at[t[1]], at[t[2]]) / 2;
        EXPECT_GE(a, -1e-12) << "a triangle wound backwards";
        sum += a;
    }
    EXPECT_NEAR(sum, area, 1e-9 * std::abs(area));
    std::vector<Point2D> flat;
    for (const auto& p : points)
        flat.push_back({p[0], p[1]});
    double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
    for (const auto& p : points) {
        lo_u = std::min(lo_u, p[0]), hi_u = std::max(hi_u, p[0]);
        lo_v = std::min(lo_v, p[1]), hi_v = std::max(hi_v, p[1]);
    }
    for (int i = 0; i <= 60; ++i) {
        for (int j = 0; j <= 60; ++j) {
            // Off the lattice of the corners, so that no sample falls on an edge.
            const std::array<double, 2> q{lo_u + (hi_u - lo_u) * (i + 0.0137) / 60.3,
                                          lo_v + (hi_v - lo_v) * (j + 0.0291) / 60.7};
            int covered = 0;
            for (const Index3& t : m.triangles) {
                const auto &a = at[t[0]], &b = at[t[1]], &c = at[t[2]];
                covered += cross2(a, b, q) > 0 && cross2(b, c, q) > 0 && cross2(c, a, q) > 0;
            }
            const bool inside =
                point_in_polygon(flat.data(), static_cast<std::uint32_t>(n), q[0], q[1]);
            EXPECT_EQ(covered, inside ? 1 : 0) << "at " << q[0] << ", " << q[1];
        }
    }
}

TEST(ObjReader, SplitsConcaveFacesOnTheirOwnPlane) {
    // An L, a comb and a star: each in the plane z, x and y, both windings.
    const std::vector<std::vector<std::array<double, 2>>> faces{
        {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
        {{0, 0},
         {5, 0},
         {5, 3},
         {4, 3},
         {4, 1},
         {3, 1},
         {3, 3},
         {2, 3},
         {2, 1},
         {1, 1},
         {1, 3},
         {0, 3}},
        {{0, -3},
         {0.7, -1},
         {3, -1},
         {1.2, 0.4},
         {2, 3},
         {0, 1.2},
         {-2, 3},
         {-1.2, 0.4},
         {-3, -1},
         {-0.7, -1}},
    };
    const std::vector<std::pair<Vec3, Vec3>> planes{{{1, 0, 0}, {0, 1, 0}},
                                                    {{0, 1, 0}, {0, 0, 1}},
                                                    {{0, 0, 1}, {1, 0, 0}},
                                                    {{0, 1, 0}, {1, 0, 0}},
                                                    {{0.6, 0.8, 0}, {0, 0, 1}}};
    for (const auto& face : faces) {
        for (const auto& [u, v] : planes) {
            SCOPED_TRACE(face_text(face, u, v));
            expect_tiles(face, read_ok(face_text(face, u, v)));
        }
    }
}

TEST(ObjReader, SplitsKeyholeFaces) {
    // A square ring: outside counter-clockwise, a bridge from (0, 0) to the hole at (1, 1),
    // the hole clockwise, and back over the bridge, its two ends named twice, as
    // concave_polygon.obj does.
    const std::string text =
        "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 1 1 0\nv 1 3 0\nv 3 3 0\nv 3 1 0\n"
        "f 1 2 3 4 1 5 6 7 8 5\n";
    const Mesh m = read_ok(text);
    expect_tiles({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}, {1, 1}, {1, 3}, {3, 3}, {3, 1}, {1, 1}},
                 m, {{0, 0}, {4, 0}, {4, 4}, {0, 4}, {1, 1}, {1, 3}, {3, 3}, {3, 1}});
    // Nothing covers the hole.
    for (const Index3& t : m.triangles) {
        const Vec3 centre = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3;
        EXPECT_FALSE(centre.x > 1 && centre.x < 3 && centre.y > 1 && centre.y < 3);
    }
}

TEST(ObjReader, SplitsFacesWithRepeatedAndCollinearCorners) {
    // An L with a corner repeated, corners along its edges, and a zero-width spike.
    const std::vector<std::array<double, 2>> face{{0, 0}, {1, 0}, {2, 0}, {2, 0}, {2, 1}, {1.5, 1},
                                                  {1, 1}, {1, 2}, {1, 3}, {1, 2}, {0, 2}, {0, 1}};
    expect_tiles(face, read_ok(face_text(face)));
}

TEST(ObjReader, ConvexFacesStayFans) {
    // The split every OBJ reader makes, and the one Tessera made before it split concave faces:
    // the images of convex meshes do not change.
    const Mesh hexagon = read_ok(face_text({{0, 0}, {1, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 1}}));
    EXPECT_EQ(hexagon.triangles, (std::vector<Index3>{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}}));
    // Reversed, and with a straight corner.
    const Mesh reversed = read_ok(face_text({{0, 0}, {0, 1}, {1, 1}, {2, 1}, {1, 0}}));
    EXPECT_EQ(reversed.triangles, (std::vector<Index3>{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
}

TEST(ObjReader, SplitIsDeterministicAndKeepsCornerData) {
    const std::string text =
        "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
        "vt 0 0\nvt 1 0\nvt 1 0.5\nvt 0.5 0.5\nvt 0.5 1\nvt 0 1\n"
        "vn 0 0 1\nvn 0 0.1 1\nvn 0 0.2 1\nvn 0 0.3 1\nvn 0 0.4 1\nvn 0 0.5 1\n"
        "f 1/1/1 2/2/2 3/3/3 4/4/4 5/5/5 6/6/6\n";
    const Mesh m = read_ok(text);
    ASSERT_EQ(m.triangles.size(), 4u);
    ASSERT_EQ(m.uv_indices.size(), 4u);
    ASSERT_EQ(m.normal_indices.size(), 4u);
    // Every array names the same corner: here position, uv and normal share their numbers.
    EXPECT_EQ(m.uv_indices, m.triangles);
    EXPECT_EQ(m.normal_indices, m.triangles);
    EXPECT_EQ(read_ok(text).triangles, m.triangles);
}

TEST(ObjReader, ReadsTextureCoordinates) {
    const Mesh m = read_ok(std::string(kSquare) +
                           "vt 0.25 0.75\nvt 1\nvt 0.5 0.5 0.9\n"
                           "f 1/1 2/2 3/3\nf 1 3 4\nf 1/-1 3/-2 4/-3\n");
    EXPECT_EQ(m.uvs, (std::vector<std::array<double, 2>>{{0.25, 0.75}, {1, 0}, {0.5, 0.5}}));
    EXPECT_EQ(m.uv_indices, (std::vector<Index3>{{0, 1, 2}, {kNo, kNo, kNo}, {2, 1, 0}}));
    // Without a face that uses them, none.
    const Mesh unused = read_ok(std::string(kSquare) + "vt 0 0\nf 1 2 3\n");
    EXPECT_TRUE(unused.uvs.empty());
    EXPECT_TRUE(unused.uv_indices.empty());
}

TEST(ObjReader, RecordsMaterialsPerTriangle) {
    const Mesh m = read_ok(std::string(kSquare) +
                           "mtllib a.mtl b.mtl\nf 1 2 3\nusemtl  Hard Shiny Plastic \n"
                           "f 1 2 3 4\nmtllib a.mtl c.mtl\nusemtl b # comment\nf 1 2 3\n"
                           "usemtl Hard Shiny Plastic\nf 2 3 4\nusemtl\nf 1 2 4\n");
    EXPECT_EQ(m.mtllibs, (std::vector<std::string>{"a.mtl", "b.mtl", "c.mtl"}));
    EXPECT_EQ(m.material_names, (std::vector<std::string>{"Hard Shiny Plastic", "b"}));
    constexpr std::uint32_t kNone = Mesh::kNoMaterial;
    EXPECT_EQ(m.triangle_materials, (std::vector<std::uint32_t>{kNone, 0, 0, 1, 0, kNone}));
    const Mesh plain = read_ok(std::string(kSquare) + "f 1 2 3\n");
    EXPECT_TRUE(plain.triangle_materials.empty());
    EXPECT_TRUE(plain.material_names.empty());
}

std::vector<ObjWarning> warnings_of(const std::string& text) {
    std::vector<ObjWarning> w;
    EXPECT_TRUE(read_obj(text, &w).has_value());
    return w;
}

TEST(ObjReader, UnusableNormalsAreKeptAsZeroAndWarned) {
    std::vector<ObjWarning> w;
    const auto m = read_obj(std::string(kSquare) +
                                "vn 0 0 1\nvn 0 0 0\nvn nan 0 1\nvn 1e200 1e200 0\n"
                                "f 1//1 2//2 3//1\nf 1//1 2//1 3//1\nf 1//3 3//4 4//1\n",
                            &w);
    ASSERT_TRUE(m.has_value()) << m.error().message;
    EXPECT_EQ(m->normals, (std::vector<Vec3>{{0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}));
    EXPECT_EQ(m->normal_indices, (std::vector<Index3>{{0, 1, 0}, {0, 0, 0}, {2, 3, 0}}));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0].line, 6);
    EXPECT_EQ(w[0].message,
              "3 normals (vn) of zero length or not finite, the first here; 2 triangles naming "
              "them shade with their face's own normal instead");
    EXPECT_EQ(obj_warning_text(w[0]).substr(0, 9), "line 6: 3");
}

TEST(ObjReader, WarnsOfWhatItIgnores) {
    const auto w = warnings_of(
        "v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0 1 1 1\nl 1 2\np 3\ncurv 0 1 1 2\nl 2 3\n"
        "o thing\ng group\ns 1\ns off\nf 1 2 3\n");
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0].line, 2);
    EXPECT_EQ(w[0].message,
              "vertex colours ignored (numbers after v x y z w) on 2 vertices, the first here");
    EXPECT_EQ(w[1].line, 4);
    EXPECT_EQ(w[1].message,
              "4 statements that Tessera does not read ignored (l 2, p 1, curv 1), the first "
              "here; only faces are drawn");
    EXPECT_TRUE(warnings_of(std::string(kSquare) + "vt 0 0\nf 1/1 2/1 3/1\n").empty());
}

TEST(ObjReader, WarnsOfAMeshWithoutFaces) {
    for (const std::string text : {"", "# nothing\n", "v 0 0 0\np 1\n"}) {
        const auto w = warnings_of(text);
        ASSERT_FALSE(w.empty()) << text;
        EXPECT_EQ(w.back().line, 0);
        EXPECT_EQ(w.back().message, "has no faces: the mesh is empty");
    }
}

}  // namespace
}  // namespace tessera::detail
