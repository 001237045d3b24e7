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

  private:
    const char* at_;
    const char* end_;
};

enum class Keyword { other, vertex, normal, face };

// The statement a line makes, by its first token.
Keyword keyword(Tokens& tokens) {
    std::string_view word;
    if (!tokens.next(word)) return Keyword::other;
    if (word == "v") return Keyword::vertex;
    if (word == "vn") return Keyword::normal;
    if (word == "f") return Keyword::face;
    return Keyword::other;  // vt, o, g, s, usemtl, mtllib, l, p, ...: nothing a mesh uses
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
// meshes of millions of triangles).
std::optional<std::string> parse_number(std::string_view token, double& out) {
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
    if (!std::isfinite(out)) return quote(token) + " is not a finite number";
    return std::nullopt;
}

struct Corner {
    std::uint32_t position;
    std::uint32_t normal;  // Mesh::kNoNormals when the corner names none
};

// Reads statements into a mesh. A reader of a chunk of the text starts with the counts of the
// vertices and normals before it, so that its indices resolve as in a read of the whole.
class Reader {
  public:
    Reader(std::size_t positions_before = 0, std::size_t normals_before = 0)
        : positions_before_(positions_before), normals_before_(normals_before) {}

    // A reader of a chunk whose predecessors are not counted yet: absolute indices are taken
    // as they are and checked later (needs()); a relative one stops it (relative()).
    static Reader deferred() {
        Reader r;
        r.deferred_ = true;
        return r;
    }
    bool relative() const { return relative_; }
    // How many vertices and normals must come before the chunk for its indices to be valid.
    long long positions_needed() const { return positions_needed_; }
    long long normals_needed() const { return normals_needed_; }

    // Reads the lines of `text`; the first problem, on its line of `text`, stops it.
    std::optional<ObjError> read(std::string_view text) {
        int line = 0;
        std::optional<ObjError> error;
        for_each_line(text, [&](std::string_view l) {
            ++line;
            if (auto message = statement(l)) error = ObjError{line, *std::move(message)};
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

    // The mesh as read_obj() hands it out.
    Mesh finish() && {
        if (!any_normals_) mesh_.normals.clear();  // unused normals would read as per-position
        mesh_.from_obj = true;
        return std::move(mesh_);
    }

  private:
    using Problem = std::optional<std::string>;

    Problem statement(std::string_view line) {
        Tokens tokens(line);
        switch (keyword(tokens)) {
            case Keyword::vertex:
                return vertex(tokens);
            case Keyword::normal:
                return normal(tokens);
            case Keyword::face:
                return face(tokens);
            default:
                return std::nullopt;
        }
    }

    static Problem coordinates(Tokens& tokens, Vec3& v, const char* what) {
        std::string_view token;
        for (int k = 0; k < 3; ++k) {
            if (!tokens.next(token)) return std::string(what) + " needs 3 coordinates";
            if (auto p = parse_number(token, v[k])) return p;
        }
        return std::nullopt;
    }

    Problem vertex(Tokens& tokens) {
        Vec3 v;
        if (auto p = coordinates(tokens, v, "vertex")) return p;
        // Further numbers are the optional w, or the vertex colours some exporters append.
        std::string_view token;
        double ignored;
        while (tokens.next(token)) {
            if (auto p = parse_number(token, ignored)) return p;
        }
        push_back_huge(mesh_.positions, v);
        return std::nullopt;
    }

    Problem normal(Tokens& tokens) {
        Vec3 n;
        if (auto p = coordinates(tokens, n, "normal")) return p;
        std::string_view token;
        if (tokens.next(token)) return "normal has more than 3 coordinates";
        if (n == Vec3{0, 0, 0}) return "normal has zero length";
        push_back_huge(mesh_.normals, n);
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

    // v, v/vt, v//vn or v/vt/vn; texture coordinates are checked for form only, since no vt is
    // kept.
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
        if (auto p = deferred_ ? defer(v, mesh_.positions.size(), positions_needed_, c.position)
                               : resolve(v, positions_before_ + mesh_.positions.size(), "face",
                                         "vertices", c.position)) {
            return p;
        }
        if (!vt.empty()) {
            long long ignored;
            const auto [end, ec] = std::from_chars(vt.data(), vt.data() + vt.size(), ignored);
            if (ec != std::errc() || end != vt.data() + vt.size()) {
                return "texture index " + quote(vt) + " is not an integer";
            }
        }
        c.normal = Mesh::kNoNormals;
        if (has_vn) {
            if (auto p = deferred_ ? defer(vn, mesh_.normals.size(), normals_needed_, c.normal)
                                   : resolve(vn, normals_before_ + mesh_.normals.size(), "normal",
                                             "normals", c.normal)) {
                return p;
            }
        }
        return std::nullopt;
    }

    Problem face(Tokens& tokens) {
        corners_.clear();
        std::string_view token;
        while (tokens.next(token)) {
            Corner c;
            if (auto p = corner(token, c)) return p;
            corners_.push_back(c);
        }
        if (corners_.size() < 3) {
            return "face has " + std::to_string(corners_.size()) + " corners; it needs at least 3";
        }
        for (std::size_t i = 1; i + 1 < corners_.size(); ++i) {
            const Corner &a = corners_[0], &b = corners_[i], &c = corners_[i + 1];
            push_back_huge(mesh_.triangles, Index3{a.position, b.position, c.position});
            // A triangle is smooth only if all its corners name a normal: interpolating with a
            // made-up normal at one corner would shade worse than the flat geometric normal.
            const bool smooth = a.normal != Mesh::kNoNormals && b.normal != Mesh::kNoNormals &&
                                c.normal != Mesh::kNoNormals;
            if (smooth && !any_normals_) {
                // Until a first smooth triangle, normal_indices stay empty (most meshes have
                // none): its flat predecessors get theirs now.
                any_normals_ = true;
                reserve_huge(mesh_.normal_indices, mesh_.triangles.capacity());
                mesh_.normal_indices.assign(mesh_.triangles.size() - 1,
                                            {Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals});
            }
            if (smooth) {
                push_back_huge(mesh_.normal_indices, Index3{a.normal, b.normal, c.normal});
            } else if (any_normals_) {
                push_back_huge(mesh_.normal_indices,
                               Index3{Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals});
            }
        }
        return std::nullopt;
    }

    std::size_t positions_before_;
    std::size_t normals_before_;
    bool deferred_ = false;
    bool relative_ = false;
    long long positions_needed_ = 0;
    long long normals_needed_ = 0;
    Mesh mesh_;
    std::vector<Corner> corners_;  // of the current face, kept to reuse its storage
    bool any_normals_ = false;
};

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

// The readers of consecutive chunks, each starting with the vertices and normals before it.
std::vector<Reader> counted_readers(const std::vector<std::string_view>& parts, unsigned threads) {
    struct Counts {
        std::size_t positions = 0, normals = 0;
    };
    std::vector<Counts> counts(parts.size());
    parallel_for(parts.size(), threads, [&](std::size_t i) {
        for_each_line(parts[i], [&](std::string_view line) {
            Tokens tokens(line);
            const Keyword k = keyword(tokens);
            counts[i].positions += k == Keyword::vertex;
            counts[i].normals += k == Keyword::normal;
            return true;
        });
    });
    std::vector<Reader> readers;
    readers.reserve(parts.size());
    Counts before;
    for (const Counts& c : counts) {
        readers.emplace_back(before.positions, before.normals);
        before.positions += c.positions;
        before.normals += c.normals;
    }
    return readers;
}

// The meshes of the chunks' readers, in order, as one.
Mesh join(const std::vector<Reader>& readers) {
    std::size_t positions = 0, normals = 0, triangles = 0;
    bool any_normals = false;
    for (const Reader& r : readers) {
        positions += r.mesh().positions.size();
        normals += r.mesh().normals.size();
        triangles += r.mesh().triangles.size();
        any_normals = any_normals || r.any_normals();
    }
    Mesh mesh;
    reserve_huge(mesh.positions, positions);
    reserve_huge(mesh.normals, any_normals ? normals : 0);
    reserve_huge(mesh.triangles, triangles);
    reserve_huge(mesh.normal_indices, any_normals ? triangles : 0);
    for (const Reader& r : readers) {
        const Mesh& part = r.mesh();
        append(mesh.positions, part.positions);
        append(mesh.triangles, part.triangles);
        if (!any_normals) continue;
        append(mesh.normals, part.normals);
        if (r.any_normals()) {
            append(mesh.normal_indices, part.normal_indices);
        } else {
            mesh.normal_indices.resize(mesh.normal_indices.size() + part.triangles.size(),
                                       {Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals});
        }
    }
    mesh.from_obj = true;
    return mesh;
}

// The chunks read at once, then joined in order: the mesh that a read of the whole text gives,
// or nothing where that read fails (it names the problem). Absolute indices need no count of
// what comes before a chunk, only a check after; relative ones make the chunks read again,
// each knowing the vertices and normals before it.
std::optional<Mesh> read_parallel(std::string_view text, unsigned threads) {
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
    long long positions = 0, normals = 0;
    for (const Reader& r : readers) {
        if (r.positions_needed() > positions || r.normals_needed() > normals) return std::nullopt;
        positions += static_cast<long long>(r.mesh().positions.size());
        normals += static_cast<long long>(r.mesh().normals.size());
    }
    return join(readers);
}

}  // namespace

Expected<Mesh, ObjError> read_obj(std::string_view text, int threads, std::size_t parallel_bytes) {
    const unsigned n = threads > 0 ? static_cast<unsigned>(threads)
                                   : std::max(1u, std::thread::hardware_concurrency());
    if (n > 1 && text.size() >= parallel_bytes) {
        if (auto mesh = read_parallel(text, n)) return *std::move(mesh);
    }
    return read_obj(text);
}

Expected<Mesh, ObjError> read_obj(std::string_view text) {
    Reader reader;
    reader.reserve_for(text.size());
    if (auto error = reader.read(text)) return Unexpected{*std::move(error)};
    return std::move(reader).finish();
}

}  // namespace tessera::detail
