// The parallel OBJ reader against the serial one: the same mesh, the same error, wherever the
// chunk boundaries fall.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene/obj_reader.h"

namespace tessera::detail {
namespace {

// A read with its warnings.
struct Read {
    Expected<Mesh, ObjError> mesh;
    std::vector<ObjWarning> warnings;
    explicit operator bool() const { return mesh.has_value(); }
    bool has_value() const { return mesh.has_value(); }
    const Mesh* operator->() const { return &*mesh; }
    const ObjError& error() const { return mesh.error(); }
};

Read serial_read(const std::string& text) {
    std::vector<ObjWarning> warnings;
    auto mesh = read_obj(text, &warnings);
    return {std::move(mesh), std::move(warnings)};
}

Read parallel_read(const std::string& text, int threads,
                   std::size_t parallel_bytes = kObjParallelBytes) {
    std::vector<ObjWarning> warnings;
    auto mesh = read_obj(text, threads, parallel_bytes, &warnings);
    return {std::move(mesh), std::move(warnings)};
}

void expect_same(const Read& serial, const Read& parallel, const std::string& what) {
    ASSERT_EQ(serial.has_value(), parallel.has_value()) << what;
    if (!serial) {
        EXPECT_EQ(parallel.error().line, serial.error().line) << what;
        EXPECT_EQ(parallel.error().message, serial.error().message) << what;
        return;
    }
    EXPECT_EQ(parallel->positions, serial->positions) << what;
    EXPECT_EQ(parallel->triangles, serial->triangles) << what;
    EXPECT_EQ(parallel->normals, serial->normals) << what;
    EXPECT_EQ(parallel->normal_indices, serial->normal_indices) << what;
    EXPECT_EQ(parallel->uvs, serial->uvs) << what;
    EXPECT_EQ(parallel->uv_indices, serial->uv_indices) << what;
    EXPECT_EQ(parallel->mtllibs, serial->mtllibs) << what;
    EXPECT_EQ(parallel->material_names, serial->material_names) << what;
    EXPECT_EQ(parallel->triangle_materials, serial->triangle_materials) << what;
    EXPECT_EQ(parallel->from_obj, serial->from_obj) << what;
    ASSERT_EQ(parallel.warnings.size(), serial.warnings.size()) << what;
    for (std::size_t i = 0; i < serial.warnings.size(); ++i) {
        EXPECT_EQ(parallel.warnings[i].line, serial.warnings[i].line) << what;
        EXPECT_EQ(parallel.warnings[i].message, serial.warnings[i].message) << what;
    }
}

// Every statement kind the readers treat apart: relative and absolute indices, normals,
// texture indices, polygons (a concave one), materials, comments, blank and CRLF lines, an
// unusable normal, other statements.
const std::string kBody =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\n"
    "f -3 -2 -1\n"
    "usemtl red\n"
    "v 0.5 0.2 0\n"
    "f -4 -3 -1 -2\n"
    "mtllib a.mtl b.mtl\n"
    "vn 0 0 0\n"
    "f -4//-1 -3//-1 -2//-1\n"
    "usemtl blue\n"
    "l 1 2\n"
    "vn 0 0 1\r\n"
    "v 0 1 0 # trailing comment\n"
    "f 1//1 2//1 3//1 4//1\n"
    "\n"
    "# a comment line\n"
    "vt 0.5 0.5\n"
    "f -1/1 -2/1/-1 -3\n"
    "vn 1 0 0\n"
    "f 1/1/-1 2/1/-2 -1/1/-1\r\n"
    "g group\n"
    "usemtl red\n"
    "v 1 0 0 0.5 0.5 0.5\n"
    "f 1 2 3 4\n";

// Under ThreadSanitizer, which looks for races rather than for the places of the cuts (and
// makes each thread's start cost milliseconds), a few of the cuts and thread counts.
#if defined(__SANITIZE_THREAD__)
constexpr std::size_t kPadStep = 13;
constexpr int kThreadCounts[] = {2, 8};
#elif defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer, every third cut and four thread counts: it looks for bad reads and
// writes at the cuts, and Release walks every cut and count.
constexpr std::size_t kPadStep = 3;
constexpr int kThreadCounts[] = {1, 2, 3, 8};
#else
constexpr std::size_t kPadStep = 1;
constexpr int kThreadCounts[] = {1, 2, 3, 4, 5, 6, 7, 8};
#endif

TEST(ObjReaderParallel, MatchesTheSerialReaderWhereverChunksFall) {
    for (int copies : {1, 3}) {
        std::string body;
        for (int i = 0; i < copies; ++i)
            body += kBody;
        // Shifting the text by a comment of every length moves the cuts through every place.
        for (std::size_t pad = 0; pad < 40; pad += kPadStep) {
            std::string text = "#";
            text.append(pad, 'x');
            text += '\n';
            text += body;
            for (bool last_newline : {true, false}) {
                if (!last_newline) text.pop_back();
                const Read serial = serial_read(text);
                ASSERT_TRUE(serial) << serial.error().message;
                for (const int threads : kThreadCounts) {
                    expect_same(
                        serial, parallel_read(text, threads, 0),
                        "pad " + std::to_string(pad) + ", threads " + std::to_string(threads));
                }
            }
        }
    }
}

TEST(ObjReaderParallel, SplitsConcaveFacesAsTheSerialReader) {
    // Each face a concave hexagon (an arrow) over vertices of its own and of the face before.
    std::string text;
    for (int i = 0; i < 60; ++i) {
        const std::string x = std::to_string(i);
        text += "v " + x + " 0 0\nv " + x + ".9 0 0\nv " + x + ".5 0.3 0\n";
        text += i == 0 ? "f 1 2 3 1 2 3\n"
                       : "f " + std::to_string(3 * i - 2) + " " + std::to_string(3 * i + 1) + " " +
                             std::to_string(3 * i + 3) + " " + std::to_string(3 * i + 2) + " " +
                             std::to_string(3 * i) + " " + std::to_string(3 * i - 1) + "\n";
    }
    const Read serial = serial_read(text);
    ASSERT_TRUE(serial) << serial.error().message;
    for (const int threads : kThreadCounts)
        expect_same(serial, parallel_read(text, threads, 0), "threads " + std::to_string(threads));
}

TEST(ObjReaderParallel, FlatMeshesKeepNoNormals) {
    std::string text;
    for (int i = 0; i < 50; ++i)
        text += "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3 -2 -1\n";
    for (const int threads : kThreadCounts) {
        const auto parallel = parallel_read(text, threads, 0);
        expect_same(serial_read(text), parallel, "threads " + std::to_string(threads));
        ASSERT_TRUE(parallel);
        EXPECT_TRUE(parallel->normals.empty());
        EXPECT_TRUE(parallel->normal_indices.empty());
    }
}

TEST(ObjReaderParallel, GivesTheSerialReadersErrorInAnyChunk) {
    const std::vector<std::string> bad{"f 1 2 1000",   "f -1000 1 2", "v 1 x 3",
                                       "f 1//999 2 3", "f 1/999 2 3", "f 1 2"};
    for (const std::string& line : bad) {
        for (int at : {0, 7, 20, 39}) {
            std::string text;
            for (int i = 0; i < 40; ++i)
                text += i == at ? line + '\n' : kBody;
            const Read serial = serial_read(text);
            ASSERT_FALSE(serial) << line;
            for (const int threads : kThreadCounts)
                expect_same(serial, parallel_read(text, threads, 0),
                            line + " at " + std::to_string(at));
        }
    }
}

// Absolute indices only, which the chunks read without counting what comes before them.
std::string absolute_body(int copies) {
    std::string text;
    for (int i = 0; i < copies; ++i) {
        const std::string a = std::to_string(3 * i + 1), b = std::to_string(3 * i + 2),
                          c = std::to_string(3 * i + 3), n = std::to_string(i + 1);
        text += "v " + a + " 0 0\nv 0 " + b + " 0\r\nv 0 0 " + c + "\nvn 0 0 1\nvt 0 1\n";
        text += "f " + a + " " + b + " " + c + " # comment\n";
        text += "f " + a + "//" + n + " " + b + "/" + n + "/" + n + " " + c + "//" + n + "\n";
        text += "f 1 2 " + c + "\n";
    }
    return text;
}

TEST(ObjReaderParallel, AbsoluteIndicesMatchTheSerialReader) {
    for (std::size_t pad = 0; pad < 30; ++pad) {
        std::string text = "#";
        text.append(pad, 'x');
        text += '\n';
        text += absolute_body(12);
        const Read serial = serial_read(text);
        ASSERT_TRUE(serial) << serial.error().message;
        for (const int threads : kThreadCounts)
            expect_same(serial, parallel_read(text, threads, 0), "pad " + std::to_string(pad));
    }
}

TEST(ObjReaderParallel, AbsoluteIndicesGiveTheSerialReadersError) {
    // An index one past the vertices or normals read so far, valid only later in the text.
    for (const char* bad :
         {"f 1 2 %v\n", "f 1//%n 2//1 3//1\n", "f 1/%n 2/1 3/1\n", "f 1 2 99999999999\n"}) {
        for (int at : {0, 5, 11}) {
            std::string text;
            for (int i = 0; i < 12; ++i) {
                text += absolute_body(i + 1).substr(absolute_body(i).size());
                if (i != at) continue;
                std::string line = bad;
                if (auto p = line.find("%v"); p != std::string::npos)
                    line.replace(p, 2, std::to_string(3 * i + 4));
                if (auto p = line.find("%n"); p != std::string::npos)
                    line.replace(p, 2, std::to_string(i + 2));
                text += line;
            }
            const Read serial = serial_read(text);
            ASSERT_FALSE(serial) << bad << " at " << at;
            for (const int threads : kThreadCounts)
                expect_same(serial, parallel_read(text, threads, 0), bad);
        }
    }
}

TEST(ObjReaderParallel, TakesLargeTextsInChunksByDefault) {
    std::string text;
    while (text.size() < kObjParallelBytes)
        text += kBody;
    std::string absolute;
    while (absolute.size() < kObjParallelBytes)
        absolute += absolute_body(100);
    for (int threads : {0, 1, 2, 3}) {
        expect_same(serial_read(text), parallel_read(text, threads),
                    "threads " + std::to_string(threads));
        expect_same(serial_read(absolute), parallel_read(absolute, threads), "absolute");
    }
}

}  // namespace
}  // namespace tessera::detail
