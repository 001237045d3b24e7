#include "scene/mtl_reader.h"

#include <charconv>
#include <cmath>
#include <optional>

namespace tessera::detail {
namespace {

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && is_space(s.back()))
        s.remove_suffix(1);
    return s;
}

// The next word of `rest`, removed from it ("" at the end).
std::string_view next_word(std::string_view& rest) {
    rest = trim(rest);
    std::size_t n = 0;
    while (n < rest.size() && !is_space(rest[n]))
        ++n;
    const std::string_view word = rest.substr(0, n);
    rest.remove_prefix(n);
    return word;
}

std::optional<double> number(std::string_view word) {
    double v = 0;
    if (!word.empty() && word.front() == '+') word.remove_prefix(1);
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
    if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

// What one newmtl block says, before it becomes a Material.
struct Block {
    MtlMaterial out;
    int line = 0;
    std::optional<Color> kd, ks;
    std::optional<double> ns, d, tr, ni;
    int d_line = 0, tr_line = 0, ni_line = 0, ns_line = 0;
    int illum = 2;  // highlights on, as where an exporter writes Ks without illum
};

struct Failure {
    MtlError error;
};

[[noreturn]] void fail(int line, std::string message) {
    throw Failure{{line, std::move(message)}};
}

double mean(const Color& c) {
    return (c.x + c.y + c.z) / 3;
}

// The block as Tessera's material: the mapping docs/scene-format.md documents.
MtlMaterial finish(Block& b, MtlLibrary& lib) {
    Material& m = b.out.material;
    const std::string where = "line " + std::to_string(b.line) + " (" + b.out.name + "): ";
    if (b.kd) m.color = *b.kd;
    // d is the opacity, Tr (an extension) its complement. Where both are given and
    // disagree, d wins: it is the statement of the specification.
    double opacity = 1;
    if (b.d) {
        opacity = *b.d;
        if (b.tr && std::fabs(*b.tr - (1 - *b.d)) > 1e-6) {
            lib.notes.push_back(where + "d " + std::to_string(*b.d) + " (line " +
                                std::to_string(b.d_line) + ") and Tr " + std::to_string(*b.tr) +
                                " (line " + std::to_string(b.tr_line) +
                                ") disagree; d wins, Tr is 1 - d");
        }
    } else if (b.tr) {
        opacity = 1 - *b.tr;
    }
    // The dissolve weighs the surface's own light against what lies behind it.
    m.diffuse = opacity;
    m.transparency = 1 - opacity;
    const bool highlights = b.illum >= 2;
    const bool ray_traced_reflection = b.illum >= 3 && b.illum <= 7;
    const bool refraction = b.illum == 6 || b.illum == 7;
    const double ks = b.ks ? mean(*b.ks) : 0;
    m.specular = highlights ? ks * opacity : 0;
    m.reflectivity = ray_traced_reflection ? ks : 0;
    if (b.ns) {
        if (*b.ns > 0) {
            m.shininess = *b.ns;
        } else {
            m.shininess = 1;
            if (m.specular > 0) {
                lib.notes.push_back("line " + std::to_string(b.ns_line) + " (" + b.out.name +
                                    "): Ns " + std::to_string(*b.ns) +
                                    " is no exponent; shininess 1 instead");
            }
        }
    }
    if (refraction && b.ni) {
        if (*b.ni > 0) {
            m.ior = *b.ni;
        } else {
            lib.notes.push_back("line " + std::to_string(b.ni_line) + " (" + b.out.name + "): Ni " +
                                std::to_string(*b.ni) + " is no index; ior 1 instead");
        }
    }
    return std::move(b.out);
}

// "Kd r [g b]": one number is grey. Components must be finite and not negative.
std::optional<Color> color(std::string_view rest, int line, std::string_view keyword) {
    std::string_view first = next_word(rest);
    if (first == "spectral" || first == "xyz") return std::nullopt;  // not read: counted
    double c[3];
    int n = 0;
    for (std::string_view w = first; !w.empty() && n < 3; w = next_word(rest)) {
        const auto v = number(w);
        if (!v)
            fail(line, std::string(keyword) + ": expected a number, got '" + std::string(w) + "'");
        if (*v < 0) fail(line, std::string(keyword) + ": must not be negative");
        c[n++] = *v;
    }
    if (n == 0) fail(line, std::string(keyword) + ": expected a colour");
    if (!trim(rest).empty()) fail(line, std::string(keyword) + ": expected at most 3 numbers");
    if (n == 2) fail(line, std::string(keyword) + ": expected 1 or 3 numbers");
    return n == 1 ? Color{c[0], c[0], c[0]} : Color{c[0], c[1], c[2]};
}

double one_number(std::string_view rest, int line, std::string_view keyword) {
    const std::string_view w = next_word(rest);
    const auto v = number(w);
    if (!v) fail(line, std::string(keyword) + ": expected a number");
    if (!trim(rest).empty()) fail(line, std::string(keyword) + ": expected one number");
    return *v;
}

// The file of a map statement, its options (-s 1 1 1, -clamp on, ...) skipped and counted.
std::string map_file(std::string_view rest, std::string_view keyword, MtlLibrary& lib) {
    while (true) {
        rest = trim(rest);
        if (!rest.starts_with('-')) break;
        const std::string_view option = next_word(rest);
        ++lib.ignored[std::string(keyword) + " " + std::string(option)];
        // An option takes numbers (up to three: -o, -s, -t) or one word (-clamp on).
        if (option == "-o" || option == "-s" || option == "-t" || option == "-mm") {
            for (int k = 0; k < 3; ++k) {
                std::string_view probe = rest;
                if (!number(next_word(probe))) break;
                next_word(rest);
            }
        } else {
            next_word(rest);
        }
    }
    return std::string(trim(rest));
}

}  // namespace

Expected<MtlLibrary, MtlError> read_mtl(std::string_view text) {
    MtlLibrary lib;
    std::optional<Block> block;
    int line = 0;
    try {
        std::size_t start = 0;
        while (start < text.size()) {
            std::size_t end = text.find('\n', start);
            if (end == std::string_view::npos) end = text.size();
            std::string_view rest = trim(text.substr(start, end - start));
            start = end + 1;
            ++line;
            if (rest.empty() || rest.starts_with('#')) continue;
            const std::string_view keyword = next_word(rest);
            if (keyword == "newmtl") {
                if (block) lib.materials.push_back(finish(*block, lib));
                block.emplace();
                block->line = line;
                block->out.name = std::string(trim(rest));
                // Blender writes an unnamed material as a bare `newmtl` (and selects it by a
                // bare `usemtl`, which names no material): read, counted, never selected.
                if (block->out.name.empty()) ++lib.ignored["newmtl without a name"];
                continue;
            }
            if (!block) {
                ++lib.ignored[std::string(keyword) + " (before any newmtl)"];
                continue;
            }
            if (keyword == "Kd") {
                if (auto c = color(rest, line, keyword)) {
                    block->kd = c;
                } else {
                    ++lib.ignored["Kd spectral/xyz"];
                }
            } else if (keyword == "Ks") {
                if (auto c = color(rest, line, keyword)) {
                    block->ks = c;
                } else {
                    ++lib.ignored["Ks spectral/xyz"];
                }
            } else if (keyword == "Ns") {
                block->ns = one_number(rest, line, keyword);
                block->ns_line = line;
            } else if (keyword == "Ni") {
                block->ni = one_number(rest, line, keyword);
                block->ni_line = line;
            } else if (keyword == "d" || keyword == "Tr") {
                if (keyword == "d" && trim(rest).starts_with("-halo")) {
                    next_word(rest);
                    ++lib.ignored["d -halo"];
                }
                const double v = one_number(rest, line, keyword);
                if (v < 0 || v > 1) fail(line, std::string(keyword) + ": must be from 0 to 1");
                (keyword == "d" ? block->d : block->tr) = v;
                (keyword == "d" ? block->d_line : block->tr_line) = line;
            } else if (keyword == "illum") {
                const double v = one_number(rest, line, keyword);
                if (v != std::floor(v) || v < 0 || v > 10) {
                    fail(line, "illum: must be a whole number from 0 to 10");
                }
                block->illum = static_cast<int>(v);
                if (v == 0 || v >= 8) ++lib.ignored["illum " + std::to_string(block->illum)];
            } else if (keyword == "map_Kd") {
                block->out.map_kd = map_file(rest, keyword, lib);
                if (block->out.map_kd.empty()) fail(line, "map_Kd: expected a file name");
            } else {
                ++lib.ignored[std::string(keyword)];
            }
        }
        if (block) lib.materials.push_back(finish(*block, lib));
    } catch (const Failure& f) {
        return Unexpected{f.error};
    }
    return lib;
}

}  // namespace tessera::detail
