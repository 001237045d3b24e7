#include "scene/obj_reader.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <system_error>
#include <thread>
#include <vector>

#include "scene/face_triangulation.h"
#include "scene/huge_pages.h"

namespace tessera::detail {
namespace {

// What a character is to the tokenizer: part of a token, a blank, or the `#` that starts a
// comment running to the end of the line.
enum CharClass : unsigned char { kToken, kBlank, kComment };

constexpr std::array<CharClass, 256> kCharClasses = [] {
    std::array<CharClass, 256> classes{};
    for (const unsigned char c : {' ', '\t', '\r', '\v', '\f'})
        classes[c] = kBlank;
    classes['#'] = kComment;
    return classes;
}();

CharClass char_class(char c) {
    return kCharClasses[static_cast<unsigned char>(c)];
}

// The whitespace-separated tokens of one line up to any `#`, one at a time without copying.
class Tokens {
  public:
    explicit Tokens(std::string_view line) : at_(line.data()), end_(line.data() + line.size()) {}

    bool next(std::string_view& token) {
        while (at_ != end_ && char_class(*at_) == kBlank)
            ++at_;
        const char* first = at_;
        while (at_ != end_ && char_class(*at_) == kToken)
            ++at_;
        token = std::string_view(first, static_cast<std::size_t>(at_ - first));
        if (at_ != end_ && char_class(*at_) == kComment) end_ = at_;
        return !token.empty();
    }

    // What is left of the line before any `#`, blanks trimmed at both ends (a name that may
    // hold spaces, as usemtl's).
    std::string_view rest() {
        while (at_ != end_ && char_class(*at_) == kBlank)
            ++at_;
        const char* last = at_;
        while (last != end_ && char_class(*last) != kComment)
            ++last;
        end_ = last;
        while (last != at_ && char_class(last[-1]) == kBlank)
            --last;
        return std::string_view(at_, static_cast<std::size_t>(last - at_));
    }

  private:
    const char* at_;
    const char* end_;
};

enum class Keyword { other, vertex, normal, texture, face, object, group, smooth, mtllib, usemtl };

// The statement a line makes, by its first token (`word`, empty for a blank line). By length
// and letters rather than by string comparisons: it runs once a line.
inline Keyword keyword(Tokens& tokens, std::string_view& word) {
    if (!tokens.next(word)) return Keyword::other;
    const char* w = word.data();
    switch (word.size()) {
        case 1:
            switch (w[0]) {
                case 'v':
                    return Keyword::vertex;
                case 'f':
                    return Keyword::face;
                case 'o':
                    return Keyword::object;
                case 'g':
                    return Keyword::group;
                case 's':
                    return Keyword::smooth;
                default:
                    return Keyword::other;
            }
        case 2:
            if (w[0] != 'v') return Keyword::other;
            return w[1] == 'n' ? Keyword::normal : w[1] == 't' ? Keyword::texture : Keyword::other;
        case 6:
            if (word == "usemtl") return Keyword::usemtl;
            if (word == "mtllib") return Keyword::mtllib;
            return Keyword::other;
        default:
            return Keyword::other;  // l, p, vp, curv, surf, ...: nothing a mesh uses (counted)
    }
}

Keyword keyword(Tokens& tokens) {
    std::string_view word;
    return keyword(tokens, word);
}

// Calls `line` on each line of `text` (split at \n; the text after the last \n, even if empty,
// is a line too) until it returns false.
template <class Line>
void for_each_line(std::string_view text, Line&& line) {
    const char* at = text.data();
    const char* const end = at + text.size();
    while (true) {
        const void* newline =
            at == end ? nullptr : std::memchr(at, '\n', static_cast<std::size_t>(end - at));
        const char* stop = newline ? static_cast<const char*>(newline) : end;
        if (!line(std::string_view(at, static_cast<std::size_t>(stop - at)))) return;
        if (stop == end) return;
        at = stop + 1;
    }
}

std::string quote(std::string_view s) {
    std::string q;
    q.reserve(s.size() + 2);
    q += '"';
    q += s;
    q += '"';
    return q;
}

// A finite double spelled exactly by `token` (from_chars, since streams are far too slow for
// meshes of millions of triangles); `finite_only` false lets inf and nan through.
std::optional<std::string> parse_number(std::string_view token, double& out,
                                        bool finite_only = true) {
    const char* first = token.data();
    const char* last = first + token.size();
    if (first != last && *first == '+' && first + 1 != last && first[1] != '-') ++first;
    const auto [end, ec] = std::from_chars(first, last, out);
    if (ec == std::errc::result_out_of_range && end == last) {
        // from_chars refuses underflow as well as overflow; strtod tells them apart.
        out = std::strtod(std::string(first, last).c_str(), nullptr);
    } else if (ec != std::errc() || end != last) {
        return quote(token) + " is not a number";
    }
    if (finite_only && !std::isfinite(out)) return quote(token) + " is not a finite number";
    return std::nullopt;
}

constexpr std::uint32_t kNo = Mesh::kNoNormals;
constexpr Index3 kNoIndex3{kNo, kNo, kNo};
// A chunk's material before its first usemtl: whatever the chunks before it left (join()).
constexpr std::uint32_t kInherited = 0xfffffffeu;

struct Corner {
    std::uint32_t position;
    std::uint32_t normal;  // kNo when the corner names none
    std::uint32_t uv;      // likewise
};

// How often something the reader replaced or left out happened, and its first line (of the
// text read, 0 for none): the stuff of a warning.
struct Tally {
    std::uint64_t count = 0;
    int line = 0;

    void add(int at, std::uint64_t n = 1) {
        if (count == 0) line = at;
        count += n;
    }
};

// Everything a read reports without failing, merged over the chunks of a parallel read.
struct Notes {
    Tally bad_normals;                                   // vn of zero length or not finite
    Tally colours;                                       // vertices with numbers after x y z w
    Tally big_faces;                                     // faces split as a fan for their size
    std::vector<std::pair<std::string, Tally>> ignored;  // statements by keyword

    bool empty() const {
        return bad_normals.count == 0 && colours.count == 0 && big_faces.count == 0 &&
               ignored.empty();
    }

    void ignore(std::string_view word, int line, std::uint64_t count = 1) {
        for (auto& [name, tally] : ignored) {
            if (name == word) return tally.add(line, count);
        }
        // Bounded whatever the text (a binary file makes words by the million): beyond 64
        // names, one bucket. Only the first few reach the warning.
        if (ignored.size() >= 64 && word != kOther) return ignore(kOther, line, count);
        ignored.emplace_back(std::string(word), Tally{});
        ignored.back().second.add(line, count);
    }

    void merge(const Notes& o, int lines_before) {
        const auto merge_tally = [&](Tally& to, const Tally& from) {
            if (from.count) to.add(from.line + lines_before, from.count);
        };
        merge_tally(bad_normals, o.bad_normals);
        merge_tally(colours, o.colours);
        merge_tally(big_faces, o.big_faces);
        for (const auto& [name, tally] : o.ignored)
            ignore(name, tally.line + lines_before, tally.count);
    }

    static constexpr std::string_view kOther = "(others)";
};

// A face of more than three corners that a chunk reader could not split yet (the positions
// of its corners may lie in other chunks): written as a fan at `first`, split after the join.
struct PendingFace {
    std::uint32_t first;    // its first triangle, in the chunk's triangles
    std::uint32_t corners;  // its corner count
};

// Reads statements into a mesh. A reader of a chunk of the text starts with the counts of the
// vertices, normals and texture coordinates before it, so that its indices resolve as in a
// read of the whole.
struct Before {
    std::size_t positions = 0, normals = 0, uvs = 0;
};

class Reader {
  public:
    // `chunk`: a reader of part of the text, which leaves faces of more than three corners as
    // fans to split later (split_pending()) and starts with an inherited material.
    explicit Reader(Before before = {}, bool chunk = false) : before_(before), chunk_(chunk) {
        if (chunk) current_material_ = kInherited;
    }

    // A reader of a chunk whose predecessors are not counted yet: absolute indices are taken
    // as they are and checked later (needs()); a relative one stops it (relative()).
    static Reader deferred() {
        Reader r({}, true);
        r.deferred_ = true;
        return r;
    }
    bool relative() const { return relative_; }
    // How many vertices, normals and texture coordinates must come before the chunk for its
    // indices to be valid.
    long long positions_needed() const { return positions_needed_; }
    long long normals_needed() const { return normals_needed_; }
    long long uvs_needed() const { return uvs_needed_; }

    // Reads the lines of `text`; the first problem, on its line of `text`, stops it.
    std::optional<ObjError> read(std::string_view text) {
        std::optional<ObjError> error;
        for_each_line(text, [&](std::string_view l) {
            ++line_;
            if (auto message = statement(l)) error = ObjError{line_, *std::move(message)};
            return !error;
        });
        return error;
    }

    // Room for the vertices and triangles of a typical `bytes` of text ("v 1.25 0.5 -3\n",
    // "f 10 11 12\n"): a first guess, so that a big mesh's arrays are not regrown from small.
    void reserve_for(std::size_t bytes) {
        reserve_huge(mesh_.positions, bytes / 32);
        reserve_huge(mesh_.triangles, bytes / 32);
    }
    // The same for a chunk of a parallel read: a chunk of a megabyte or more gets arrays at
    // least large enough for huge pages (untouched capacity costs no memory). A small one
    // gets its guess alone, so that many small reads (the tests', under AddressSanitizer,
    // which poisons every byte of a block) do not each take megabytes.
    void reserve_for_chunk(std::size_t bytes) {
        const std::size_t floor = bytes >= kHugePageBytes / 2 ? 3 * kHugePageBytes : 0;
        reserve_huge(mesh_.positions, std::max(bytes / 32, floor / sizeof(Vec3)));
        reserve_huge(mesh_.triangles, std::max(bytes / 32, floor / sizeof(Index3)));
    }

    // The mesh read, as read_obj() hands it out (for a chunk: before joining).
    const Mesh& mesh() const { return mesh_; }
    bool any_normals() const { return any_normals_; }
    bool any_uvs() const { return any_uvs_; }
    bool materials_on() const { return materials_on_; }
    std::uint32_t last_material() const { return current_material_; }
    int lines() const { return line_; }
    const Notes& notes() const { return notes_; }
    const std::vector<std::uint32_t>& bad_normals() const { return bad_normals_; }
    const std::vector<PendingFace>& pending() const { return pending_; }

    // The mesh as read_obj() hands it out, and what to warn of.
    Mesh finish(std::vector<ObjWarning>* warnings) && {
        if (!any_normals_) mesh_.normals.clear();  // unused normals would read as per-position
        if (!any_uvs_) mesh_.uvs.clear();
        mesh_.from_obj = true;
        if (warnings) {
            *warnings = obj_warnings(mesh_, notes_,
                                     any_normals_ ? bad_normals_ : std::vector<std::uint32_t>{});
        }
        return std::move(mesh_);
    }

    static std::vector<ObjWarning> obj_warnings(const Mesh& mesh, const Notes& notes,
                                                const std::vector<std::uint32_t>& bad_normals);

  private:
    using Problem = std::optional<std::string>;

    Problem statement(std::string_view line) {
        Tokens tokens(line);
        std::string_view word;
        switch (keyword(tokens, word)) {
            case Keyword::vertex:
                return vertex(tokens);
            case Keyword::normal:
                return normal(tokens);
            case Keyword::face:
                return face(tokens);
            case Keyword::texture:
                return texture(tokens);
            case Keyword::usemtl:
                return usemtl(tokens.rest());
            case Keyword::mtllib:
                for (std::string_view name; tokens.next(name);) {
                    if (std::find(mesh_.mtllibs.begin(), mesh_.mtllibs.end(), name) ==
                        mesh_.mtllibs.end()) {
                        mesh_.mtllibs.emplace_back(name);
                    }
                }
                return std::nullopt;
            case Keyword::object:
            case Keyword::group:
            case Keyword::smooth:
                return std::nullopt;  // names and smoothing groups: nothing to draw
            default:
                if (!word.empty()) notes_.ignore(printable(word), line_);
                return std::nullopt;
        }
    }

    // A keyword as a warning may show it: short, and printable ASCII only.
    static std::string printable(std::string_view word) {
        std::string out;
        for (const char c : word.substr(0, 16))
            out += (c > ' ' && c < 127) ? c : '?';
        if (word.size() > 16) out += "...";
        return out;
    }

    static Problem coordinates(Tokens& tokens, Vec3& v, const char* what, bool finite_only = true) {
        std::string_view token;
        for (int k = 0; k < 3; ++k) {
            if (!tokens.next(token)) return std::string(what) + " needs 3 coordinates";
            if (auto p = parse_number(token, v[k], finite_only)) return p;
        }
        return std::nullopt;
    }

    Problem vertex(Tokens& tokens) {
        Vec3 v;
        if (auto p = coordinates(tokens, v, "vertex")) return p;
        // A fourth number is the optional w (a weight for rational curves: nothing to a face);
        // more are the vertex colours some exporters append, which Tessera does not use.
        std::string_view token;
        double ignored;
        int extra = 0;
        while (tokens.next(token)) {
            if (auto p = parse_number(token, ignored)) return p;
            ++extra;
        }
        if (extra > 1) notes_.colours.add(line_);
        push_back_huge(mesh_.positions, v);
        return std::nullopt;
    }

    // A normal that cannot shade (zero, or not finite) is kept as zero: the triangles that
    // name it are shaded flat by the World, which counts them (normals_replaced).
    Problem normal(Tokens& tokens) {
        Vec3 n;
        if (auto p = coordinates(tokens, n, "normal", false)) return p;
        std::string_view token;
        if (tokens.next(token)) return "normal has more than 3 coordinates";
        const double len = length(n);
        if (!(len > 0) || !std::isfinite(len)) {
            notes_.bad_normals.add(line_);
            bad_normals_.push_back(static_cast<std::uint32_t>(mesh_.normals.size()));
            n = Vec3{0, 0, 0};
        }
        push_back_huge(mesh_.normals, n);
        return std::nullopt;
    }

    // u, v and an optional w (ignored); v defaults to 0, as the format says.
    Problem texture(Tokens& tokens) {
        std::array<double, 3> uvw{0, 0, 0};
        std::string_view token;
        int k = 0;
        for (; tokens.next(token); ++k) {
            if (k == 3) return "texture coordinate has more than 3 numbers";
            if (auto p = parse_number(token, uvw[static_cast<std::size_t>(k)])) return p;
        }
        if (k == 0) return "texture coordinate needs at least 1 number";
        mesh_.uvs.push_back({uvw[0], uvw[1]});
        return std::nullopt;
    }

    // The material of the faces that follow; a usemtl without a name goes back to none.
    Problem usemtl(std::string_view name) {
        if (name.empty()) {
            current_material_ = Mesh::kNoMaterial;
            return std::nullopt;
        }
        std::uint32_t index = 0;
        while (index < mesh_.material_names.size() && mesh_.material_names[index] != name)
            ++index;
        if (index == mesh_.material_names.size()) mesh_.material_names.emplace_back(name);
        if (!materials_on_) {
            // Until a first usemtl, triangle_materials stay empty (many meshes name none).
            materials_on_ = true;
            mesh_.triangle_materials.assign(mesh_.triangles.size(), current_material_);
        }
        current_material_ = index;
        return std::nullopt;
    }

    // A 1-based index, or a negative one counting back from the latest of `count` items.
    static Problem resolve(std::string_view token, std::size_t count, const char* what,
                           const char* items, std::uint32_t& out) {
        long long i = 0;
        if (plain_index(token, i)) return in_range(i, count, what, items, out);
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), i);
        if (ec == std::errc::result_out_of_range) {
            return std::string(what) + " index " + std::string(token) + " is out of range (" +
                   std::to_string(count) + " " + items + ")";
        }
        if (ec != std::errc() || end != token.data() + token.size()) {
            return std::string(what) + " index " + quote(token) + " is not an integer";
        }
        return in_range(i, count, what, items, out);
    }

    // resolve() for a deferred reader: a positive index as it is, raising `needed` to what
    // makes it valid; any other index stops the read (resolve() names what is wrong).
    Problem defer(std::string_view token, std::size_t count, long long& needed,
                  std::uint32_t& out) {
        long long i = 0;
        if (!plain_index(token, i) || i == 0 || i > (1ll << 32)) {
            relative_ = token.starts_with('-');
            return "left to a counted read";
        }
        out = static_cast<std::uint32_t>(i - 1);
        needed = std::max(needed, i - static_cast<long long>(count));
        return std::nullopt;
    }

    // Digits only, not too many for a long long: the common index, read without from_chars.
    static bool plain_index(std::string_view token, long long& out) {
        if (token.empty() || token.size() > 18) return false;
        long long v = 0;
        for (const char c : token) {
            if (c < '0' || c > '9') return false;
            v = v * 10 + (c - '0');
        }
        out = v;
        return true;
    }

    static Problem in_range(long long i, std::size_t count, const char* what, const char* items,
                            std::uint32_t& out) {
        if (i == 0) return std::string(what) + " index 0 is invalid (indices start at 1)";
        const long long n = static_cast<long long>(count);
        const long long zero_based = i > 0 ? i - 1 : n + i;
        if (zero_based < 0 || zero_based >= n) {
            return std::string(what) + " index " + std::to_string(i) + " is out of range (" +
                   std::to_string(count) + " " + items + ")";
        }
        out = static_cast<std::uint32_t>(zero_based);
        return std::nullopt;
    }

    Problem index(std::string_view token, std::size_t before, std::size_t count, long long& needed,
                  const char* what, const char* items, std::uint32_t& out) {
        return deferred_ ? defer(token, count, needed, out)
                         : resolve(token, before + count, what, items, out);
    }

    // v, v/vt, v//vn or v/vt/vn.
    Problem corner(std::string_view token, Corner& c) {
        const std::size_t slash1 = token.find('/');
        const std::string_view v = token.substr(0, slash1);
        std::string_view vt, vn;
        bool has_vn = false;
        if (slash1 != std::string_view::npos) {
            const std::string_view rest = token.substr(slash1 + 1);
            const std::size_t slash2 = rest.find('/');
            vt = rest.substr(0, slash2);
            has_vn = slash2 != std::string_view::npos;
            if (has_vn) vn = rest.substr(slash2 + 1);
            if ((!has_vn && vt.empty()) || (has_vn && vn.empty())) {
                return "face corner " + quote(token) + " is not v, v/vt, v//vn or v/vt/vn";
            }
        }
        if (auto p = index(v, before_.positions, mesh_.positions.size(), positions_needed_, "face",
                           "vertices", c.position)) {
            return p;
        }
        c.uv = kNo;
        if (!vt.empty()) {
            if (auto p = index(vt, before_.uvs, mesh_.uvs.size(), uvs_needed_, "texture",
                               "texture coordinates", c.uv)) {
                return p;
            }
        }
        c.normal = kNo;
        if (has_vn) {
            if (auto p = index(vn, before_.normals, mesh_.normals.size(), normals_needed_, "normal",
                               "normals", c.normal)) {
                return p;
            }
        }
        return std::nullopt;
    }

    Problem face(Tokens& tokens) {
        corners_.clear();
        std::string_view token;
        bool smooth = true, textured = true;
        while (tokens.next(token)) {
            Corner c;
            if (auto p = corner(token, c)) return p;
            smooth = smooth && c.normal != kNo;
            textured = textured && c.uv != kNo;
            corners_.push_back(c);
        }
        const std::size_t n = corners_.size();
        if (n < 3) return "face has " + std::to_string(n) + " corners; it needs at least 3";
        // Normals and texture coordinates go by face: a face whose corners do not all name
        // them has none (OBJ gives every corner of a face the same form), so that no triangle
        // of a split shades by made-up values.
        if (n == 3) {
            add_triangle(corners_[0], corners_[1], corners_[2], smooth, textured);
            return std::nullopt;
        }
        if (n > kMaxEarClipCorners) notes_.big_faces.add(line_);
        if (chunk_) {
            pending_.push_back({static_cast<std::uint32_t>(mesh_.triangles.size()),
                                static_cast<std::uint32_t>(n)});
            for (std::size_t i = 1; i + 1 < n; ++i)
                add_triangle(corners_[0], corners_[i], corners_[i + 1], smooth, textured);
            return std::nullopt;
        }
        points_.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            points_[i] = mesh_.positions[corners_[i].position];
        for (const auto& t : triangulator_.triangulate(points_))
            add_triangle(corners_[t[0]], corners_[t[1]], corners_[t[2]], smooth, textured);
        return std::nullopt;
    }

    void add_triangle(const Corner& a, const Corner& b, const Corner& c, bool smooth,
                      bool textured) {
        push_back_huge(mesh_.triangles, Index3{a.position, b.position, c.position});
        if (smooth && !any_normals_) {
            // Until a first smooth triangle, normal_indices stay empty (most meshes have
            // none): its flat predecessors get theirs now.
            any_normals_ = true;
            reserve_huge(mesh_.normal_indices, mesh_.triangles.capacity());
            mesh_.normal_indices.assign(mesh_.triangles.size() - 1, kNoIndex3);
        }
        if (any_normals_) {
            push_back_huge(mesh_.normal_indices,
                           smooth ? Index3{a.normal, b.normal, c.normal} : kNoIndex3);
        }
        if (textured && !any_uvs_) {
            any_uvs_ = true;
            reserve_huge(mesh_.uv_indices, mesh_.triangles.capacity());
            mesh_.uv_indices.assign(mesh_.triangles.size() - 1, kNoIndex3);
        }
        if (any_uvs_) {
            push_back_huge(mesh_.uv_indices, textured ? Index3{a.uv, b.uv, c.uv} : kNoIndex3);
        }
        if (materials_on_) push_back_huge(mesh_.triangle_materials, current_material_);
    }

    Before before_;
    bool chunk_ = false;
    bool deferred_ = false;
    bool relative_ = false;
    long long positions_needed_ = 0;
    long long normals_needed_ = 0;
    long long uvs_needed_ = 0;
    int line_ = 0;
    Mesh mesh_;
    std::vector<Corner> corners_;  // of the current face, kept to reuse its storage
    std::vector<Vec3> points_;     // likewise, their positions
    FaceTriangulator triangulator_;
    bool any_normals_ = false;
    bool any_uvs_ = false;
    bool materials_on_ = false;
    std::uint32_t current_material_ = Mesh::kNoMaterial;
    std::vector<PendingFace> pending_;
    std::vector<std::uint32_t> bad_normals_;  // indices into the mesh's normals
    Notes notes_;
};

std::string plural(std::uint64_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::vector<ObjWarning> Reader::obj_warnings(const Mesh& mesh, const Notes& notes,
                                             const std::vector<std::uint32_t>& bad_normals) {
    std::vector<ObjWarning> out;
    if (notes.bad_normals.count) {
        std::vector<bool> bad(mesh.normals.size());
        for (const std::uint32_t i : bad_normals)
            bad[i] = true;
        std::uint64_t triangles = 0;
        for (const Index3& n : mesh.normal_indices)
            triangles += n[0] != kNo && (bad[n[0]] || bad[n[1]] || bad[n[2]]);
        out.push_back({notes.bad_normals.line,
                       plural(notes.bad_normals.count, "normal (vn)", "normals (vn)") +
                           " of zero length or not finite, the first here; " +
                           plural(triangles, "triangle", "triangles") +
                           " naming them shade with their face's own normal instead"});
    }
    if (notes.big_faces.count) {
        out.push_back({notes.big_faces.line,
                       plural(notes.big_faces.count, "face", "faces") + " of more than " +
                           std::to_string(kMaxEarClipCorners) +
                           " corners, the first here, split as a fan from the first corner "
                           "(right only where the face is convex)"});
    }
    if (notes.colours.count) {
        out.push_back({notes.colours.line, "vertex colours ignored (numbers after v x y z w) on " +
                                               plural(notes.colours.count, "vertex", "vertices") +
                                               ", the first here"});
    }
    if (!notes.ignored.empty()) {
        std::vector<std::pair<std::string, Tally>> by_line = notes.ignored;
        std::stable_sort(by_line.begin(), by_line.end(), [](const auto& x, const auto& y) {
            return x.second.line < y.second.line;
        });
        std::uint64_t total = 0, rest = 0;
        std::string names;
        for (std::size_t k = 0; k < by_line.size(); ++k) {
            total += by_line[k].second.count;
            if (k >= 6) {
                rest += by_line[k].second.count;
                continue;
            }
            names += (names.empty() ? "" : ", ") + by_line[k].first + " " +
                     std::to_string(by_line[k].second.count);
        }
        if (rest) names += ", others " + std::to_string(rest);
        out.push_back({by_line.front().second.line, plural(total, "statement", "statements") +
                                                        " that Tessera does not read ignored (" +
                                                        names +
                                                        "), the first here; only faces are drawn"});
    }
    if (mesh.triangles.empty()) out.push_back({0, "has no faces: the mesh is empty"});
    return out;
}

// The text cut into about `n` chunks of whole lines (the last may end without a newline).
std::vector<std::string_view> chunks(std::string_view text, std::size_t n) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (std::size_t k = 1; k <= n && start < text.size(); ++k) {
        std::size_t end = text.size();
        if (k < n) {
            const std::size_t newline = text.find('\n', std::max(start, text.size() / n * k));
            if (newline != std::string_view::npos) end = newline + 1;
        }
        out.push_back(text.substr(start, end - start));
        start = end;
    }
    return out;
}

// Runs work(i) for every i below `count` on up to `threads` threads, the caller's included.
template <class Work>
void parallel_for(std::size_t count, unsigned threads, Work&& work) {
    std::atomic<std::size_t> next{0};
    const auto run = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < count;)
            work(i);
    };
    std::vector<std::thread> helpers;
    for (unsigned t = 1; t < threads && t < count; ++t)
        helpers.emplace_back(run);
    run();
    for (std::thread& helper : helpers)
        helper.join();
}

template <class T>
void append(std::vector<T>& to, const std::vector<T>& from) {
    to.insert(to.end(), from.begin(), from.end());
}

// The readers of consecutive chunks, each starting with the vertices, normals and texture
// coordinates before it.
std::vector<Reader> counted_readers(const std::vector<std::string_view>& parts, unsigned threads) {
    std::vector<Before> counts(parts.size());
    parallel_for(parts.size(), threads, [&](std::size_t i) {
        for_each_line(parts[i], [&](std::string_view line) {
            Tokens tokens(line);
            const Keyword k = keyword(tokens);
            counts[i].positions += k == Keyword::vertex;
            counts[i].normals += k == Keyword::normal;
            counts[i].uvs += k == Keyword::texture;
            return true;
        });
    });
    std::vector<Reader> readers;
    readers.reserve(parts.size());
    Before before;
    for (const Before& c : counts) {
        readers.emplace_back(before, true);
        before.positions += c.positions;
        before.normals += c.normals;
        before.uvs += c.uvs;
    }
    return readers;
}

// Per-triangle indices of the chunks, in order, as one: empty unless some chunk has them, a
// chunk without them filling its part with kNoIndex3.
void join_indices(Mesh& mesh, std::vector<Index3> Mesh::*indices,
                  const std::vector<Reader>& readers, bool (Reader::*has)() const,
                  std::size_t triangles) {
    bool any = false;
    for (const Reader& r : readers)
        any = any || (r.*has)();
    if (!any) return;
    std::vector<Index3>& to = mesh.*indices;
    reserve_huge(to, triangles);
    for (const Reader& r : readers) {
        if ((r.*has)()) {
            append(to, r.mesh().*indices);
        } else {
            to.resize(to.size() + r.mesh().triangles.size(), kNoIndex3);
        }
    }
}

// The chunks' materials as one: names in order of first use, as one reader would number them,
// and a chunk's triangles before its first usemtl given the material its predecessors left.
void join_materials(Mesh& mesh, const std::vector<Reader>& readers) {
    for (const Reader& r : readers) {
        for (const std::string& name : r.mesh().mtllibs) {
            if (std::find(mesh.mtllibs.begin(), mesh.mtllibs.end(), name) == mesh.mtllibs.end())
                mesh.mtllibs.push_back(name);
        }
    }
    bool any = false;
    for (const Reader& r : readers)
        any = any || r.materials_on();
    if (!any) return;
    reserve_huge(mesh.triangle_materials, mesh.triangles.size());
    std::uint32_t current = Mesh::kNoMaterial;
    std::vector<std::uint32_t> global;
    for (const Reader& r : readers) {
        const Mesh& part = r.mesh();
        global.clear();
        for (const std::string& name : part.material_names) {
            const auto at = std::find(mesh.material_names.begin(), mesh.material_names.end(), name);
            global.push_back(static_cast<std::uint32_t>(at - mesh.material_names.begin()));
            if (at == mesh.material_names.end()) mesh.material_names.push_back(name);
        }
        const auto map = [&](std::uint32_t m) {
            return m == kInherited ? current : m == Mesh::kNoMaterial ? m : global[m];
        };
        if (r.materials_on()) {
            for (const std::uint32_t m : part.triangle_materials)
                mesh.triangle_materials.push_back(map(m));
        } else {
            mesh.triangle_materials.resize(mesh.triangle_materials.size() + part.triangles.size(),
                                           current);
        }
        current = map(r.last_material());
    }
}

// Splits the faces a chunk reader left as fans, in place in the joined mesh: their corners are
// those of the fan (0, 1, 2, then each triangle's third), their positions all known now.
void split_pending(Mesh& mesh, std::size_t first_triangle, const std::vector<PendingFace>& faces) {
    FaceTriangulator triangulator;
    std::vector<Vec3> points;
    std::vector<Index3> positions, normals, uvs;
    const bool has_normals = !mesh.normal_indices.empty(), has_uvs = !mesh.uv_indices.empty();
    for (const PendingFace& face : faces) {
        const std::size_t t0 = first_triangle + face.first, n = face.corners;
        if (n == 4) {
            // Most faces of more than three corners: a quad that stays the fan it was read as.
            const Index3 &a = mesh.triangles[t0], &b = mesh.triangles[t0 + 1];
            const auto& p = mesh.positions;
            if (quad_is_fan(p[a[0]], p[a[1]], p[a[2]], p[b[2]])) continue;
        }
        // Each array's corners, gathered before the triangles are overwritten.
        const auto gather = [&](const std::vector<Index3>& from, std::vector<Index3>& to) {
            to.assign(n, kNoIndex3);
            to[0][0] = from[t0][0];
            to[1][0] = from[t0][1];
            for (std::size_t k = 0; k + 2 < n; ++k)
                to[k + 2][0] = from[t0 + k][2];
        };
        gather(mesh.triangles, positions);
        if (has_normals) gather(mesh.normal_indices, normals);
        if (has_uvs) gather(mesh.uv_indices, uvs);
        points.resize(n);
        for (std::size_t k = 0; k < n; ++k)
            points[k] = mesh.positions[positions[k][0]];
        const auto& split = triangulator.triangulate(points);
        for (std::size_t k = 0; k < split.size(); ++k) {
            const auto& c = split[k];
            const std::size_t t = t0 + k;
            mesh.triangles[t] = {positions[c[0]][0], positions[c[1]][0], positions[c[2]][0]};
            if (has_normals && normals[0][0] != kNo) {
                mesh.normal_indices[t] = {normals[c[0]][0], normals[c[1]][0], normals[c[2]][0]};
            }
            if (has_uvs && uvs[0][0] != kNo) {
                mesh.uv_indices[t] = {uvs[c[0]][0], uvs[c[1]][0], uvs[c[2]][0]};
            }
        }
    }
}

// The meshes of the chunks' readers, in order, as one, and what to warn of.
Mesh join(const std::vector<Reader>& readers, const std::vector<std::string_view>& parts,
          unsigned threads, std::vector<ObjWarning>* warnings) {
    std::size_t positions = 0, normals = 0, uvs = 0, triangles = 0;
    bool any_normals = false, any_uvs = false;
    for (const Reader& r : readers) {
        positions += r.mesh().positions.size();
        normals += r.mesh().normals.size();
        uvs += r.mesh().uvs.size();
        triangles += r.mesh().triangles.size();
        any_normals = any_normals || r.any_normals();
        any_uvs = any_uvs || r.any_uvs();
    }
    Mesh mesh;
    reserve_huge(mesh.positions, positions);
    reserve_huge(mesh.normals, any_normals ? normals : 0);
    reserve_huge(mesh.triangles, triangles);
    if (any_uvs) mesh.uvs.reserve(uvs);
    for (const Reader& r : readers) {
        append(mesh.positions, r.mesh().positions);
        append(mesh.triangles, r.mesh().triangles);
        if (any_normals) append(mesh.normals, r.mesh().normals);
        if (any_uvs) append(mesh.uvs, r.mesh().uvs);
    }
    join_indices(mesh, &Mesh::normal_indices, readers, &Reader::any_normals, triangles);
    join_indices(mesh, &Mesh::uv_indices, readers, &Reader::any_uvs, triangles);
    join_materials(mesh, readers);
    std::vector<std::size_t> first_triangle(readers.size());
    for (std::size_t i = 1; i < readers.size(); ++i)
        first_triangle[i] = first_triangle[i - 1] + readers[i - 1].mesh().triangles.size();
    std::size_t pending = 0;
    for (const Reader& r : readers)
        pending += r.pending().size();
    // Threads only where there are faces enough to pay for starting them.
    parallel_for(
        pending == 0 ? 0 : readers.size(), pending < 4096 ? 1 : threads,
        [&](std::size_t i) { split_pending(mesh, first_triangle[i], readers[i].pending()); });
    mesh.from_obj = true;
    if (warnings) {
        Notes notes;
        std::vector<std::uint32_t> bad_normals;
        int lines_before = 0;
        std::size_t normals_before = 0, last_noted = 0;
        for (std::size_t i = 0; i < readers.size(); ++i)
            last_noted = readers[i].notes().empty() ? last_noted : i;
        for (std::size_t i = 0; i < readers.size(); ++i) {
            const Reader& r = readers[i];
            if (!r.notes().empty()) notes.merge(r.notes(), lines_before);
            for (const std::uint32_t n : r.bad_normals())
                bad_normals.push_back(static_cast<std::uint32_t>(normals_before + n));
            normals_before += r.mesh().normals.size();
            // A chunk ends with a newline, so its lines are its newlines (the last one's count
            // is never needed).
            if (i < last_noted) {
                lines_before +=
                    static_cast<int>(std::count(parts[i].begin(), parts[i].end(), '\n'));
            }
        }
        if (!any_normals) bad_normals.clear();
        *warnings = Reader::obj_warnings(mesh, notes, bad_normals);
    }
    return mesh;
}

// The chunks read at once, then joined in order: the mesh that a read of the whole text gives,
// or nothing where that read fails (it names the problem). Absolute indices need no count of
// what comes before a chunk, only a check after; relative ones make the chunks read again,
// each knowing the vertices, normals and texture coordinates before it.
std::optional<Mesh> read_parallel(std::string_view text, unsigned threads,
                                  std::vector<ObjWarning>* warnings) {
    // Two chunks a thread: vertex lines cost more than face lines, and come first.
    const std::vector<std::string_view> parts = chunks(text, 2 * threads);
    std::vector<Reader> readers(parts.size(), Reader::deferred());
    std::atomic<bool> failed{false}, relative{false};
    parallel_for(parts.size(), threads, [&](std::size_t i) {
        readers[i].reserve_for_chunk(parts[i].size());
        if (readers[i].read(parts[i])) (readers[i].relative() ? relative : failed) = true;
    });
    if (failed) return std::nullopt;
    if (relative) {
        readers = counted_readers(parts, threads);
        parallel_for(parts.size(), threads, [&](std::size_t i) {
            readers[i].reserve_for_chunk(parts[i].size());
            if (readers[i].read(parts[i])) failed = true;
        });
        if (failed) return std::nullopt;
    }
    long long positions = 0, normals = 0, uvs = 0;
    for (const Reader& r : readers) {
        if (r.positions_needed() > positions || r.normals_needed() > normals ||
            r.uvs_needed() > uvs) {
            return std::nullopt;
        }
        positions += static_cast<long long>(r.mesh().positions.size());
        normals += static_cast<long long>(r.mesh().normals.size());
        uvs += static_cast<long long>(r.mesh().uvs.size());
    }
    return join(readers, parts, threads, warnings);
}

// A UTF-8 byte-order mark (Windows tools write one) is skipped; UTF-16 text, which every
// statement would misread, is refused.
std::optional<ObjError> byte_order_mark(std::string_view& text) {
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (text.starts_with("\xFE\xFF") || text.starts_with("\xFF\xFE")) {
        return ObjError{1,
                        "the text is UTF-16 (it starts with its byte-order mark); OBJ is read "
                        "as ASCII or UTF-8: convert it"};
    }
    return std::nullopt;
}

}  // namespace

std::string obj_warning_text(const ObjWarning& warning) {
    if (warning.line == 0) return warning.message;
    return "line " + std::to_string(warning.line) + ": " + warning.message;
}

Expected<Mesh, ObjError> read_obj(std::string_view text, int threads, std::size_t parallel_bytes,
                                  std::vector<ObjWarning>* warnings) {
    if (auto error = byte_order_mark(text)) return Unexpected{*std::move(error)};
    const unsigned n = threads > 0 ? static_cast<unsigned>(threads)
                                   : std::max(1u, std::thread::hardware_concurrency());
    if (n > 1 && text.size() >= parallel_bytes) {
        if (auto mesh = read_parallel(text, n, warnings)) return *std::move(mesh);
    }
    return read_obj(text, warnings);
}

Expected<Mesh, ObjError> read_obj(std::string_view text, std::vector<ObjWarning>* warnings) {
    if (auto error = byte_order_mark(text)) return Unexpected{*std::move(error)};
    Reader reader;
    reader.reserve_for(text.size());
    if (auto error = reader.read(text)) return Unexpected{*std::move(error)};
    return std::move(reader).finish(warnings);
}

}  // namespace tessera::detail
