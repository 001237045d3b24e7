#include "scene/obj_reader.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <system_error>
#include <vector>

namespace tessera::detail {
namespace {

bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The whitespace-separated tokens of one line, taken one at a time without copying.
class Tokens {
  public:
    explicit Tokens(std::string_view line) : rest_(line) {}

    bool next(std::string_view& token) {
        std::size_t i = 0;
        while (i < rest_.size() && is_blank(rest_[i]))
            ++i;
        std::size_t j = i;
        while (j < rest_.size() && !is_blank(rest_[j]))
            ++j;
        token = rest_.substr(i, j - i);
        rest_.remove_prefix(j);
        return !token.empty();
    }

  private:
    std::string_view rest_;
};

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

class Reader {
  public:
    Expected<Mesh, ObjError> read(std::string_view text) {
        std::size_t start = 0;
        int line = 0;
        while (start <= text.size()) {
            std::size_t end = text.find('\n', start);
            if (end == std::string_view::npos) end = text.size();
            ++line;
            if (auto message = statement(text.substr(start, end - start))) {
                return Unexpected{ObjError{line, *std::move(message)}};
            }
            start = end + 1;
        }
        if (!any_normals_) {
            // Normals no face uses would read as per-position normals; drop them.
            mesh_.normals.clear();
            mesh_.normal_indices.clear();
        }
        mesh_.from_obj = true;
        return std::move(mesh_);
    }

  private:
    using Problem = std::optional<std::string>;

    Problem statement(std::string_view line) {
        if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
            line = line.substr(0, hash);
        }
        Tokens tokens(line);
        std::string_view keyword;
        if (!tokens.next(keyword)) return std::nullopt;
        if (keyword == "v") return vertex(tokens);
        if (keyword == "vn") return normal(tokens);
        if (keyword == "f") return face(tokens);
        return std::nullopt;  // vt, o, g, s, usemtl, mtllib, l, p, ...: nothing a mesh uses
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
        mesh_.positions.push_back(v);
        return std::nullopt;
    }

    Problem normal(Tokens& tokens) {
        Vec3 n;
        if (auto p = coordinates(tokens, n, "normal")) return p;
        std::string_view token;
        if (tokens.next(token)) return "normal has more than 3 coordinates";
        if (n == Vec3{0, 0, 0}) return "normal has zero length";
        mesh_.normals.push_back(n);
        return std::nullopt;
    }

    // A 1-based index, or a negative one counting back from the latest of `count` items.
    static Problem resolve(std::string_view token, std::size_t count, const char* what,
                           const char* items, std::uint32_t& out) {
        long long i = 0;
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), i);
        if (ec == std::errc::result_out_of_range) {
            return std::string(what) + " index " + std::string(token) + " is out of range (" +
                   std::to_string(count) + " " + items + ")";
        }
        if (ec != std::errc() || end != token.data() + token.size()) {
            return std::string(what) + " index " + quote(token) + " is not an integer";
        }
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
        if (auto p = resolve(v, mesh_.positions.size(), "face", "vertices", c.position)) return p;
        if (!vt.empty()) {
            long long ignored;
            const auto [end, ec] = std::from_chars(vt.data(), vt.data() + vt.size(), ignored);
            if (ec != std::errc() || end != vt.data() + vt.size()) {
                return "texture index " + quote(vt) + " is not an integer";
            }
        }
        c.normal = Mesh::kNoNormals;
        if (has_vn) {
            if (auto p = resolve(vn, mesh_.normals.size(), "normal", "normals", c.normal)) return p;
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
            mesh_.triangles.push_back({a.position, b.position, c.position});
            // A triangle is smooth only if all its corners name a normal: interpolating with a
            // made-up normal at one corner would shade worse than the flat geometric normal.
            const bool smooth = a.normal != Mesh::kNoNormals && b.normal != Mesh::kNoNormals &&
                                c.normal != Mesh::kNoNormals;
            if (smooth) {
                mesh_.normal_indices.push_back({a.normal, b.normal, c.normal});
                any_normals_ = true;
            } else {
                mesh_.normal_indices.push_back(
                    {Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals});
            }
        }
        return std::nullopt;
    }

    Mesh mesh_;
    std::vector<Corner> corners_;  // of the current face, kept to reuse its storage
    bool any_normals_ = false;
};

}  // namespace

Expected<Mesh, ObjError> read_obj(std::string_view text) {
    return Reader().read(text);
}

}  // namespace tessera::detail
