#include "scene/ply_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <system_error>

#include "scene/face_triangulation.h"

namespace tessera::detail {
namespace {

// ---- the header

enum class Type : std::uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };

struct TypeName {
    std::string_view name;
    Type type;
};

constexpr TypeName kTypes[] = {
    {"char", Type::i8},   {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
    {"short", Type::i16}, {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
    {"int", Type::i32},   {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
    {"float", Type::f32}, {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64},
};

std::size_t size_of(Type t) {
    switch (t) {
        case Type::i8:
        case Type::u8:
            return 1;
        case Type::i16:
        case Type::u16:
            return 2;
        case Type::i32:
        case Type::u32:
        case Type::f32:
            return 4;
        case Type::f64:
            return 8;
    }
    return 1;
}

bool is_integer(Type t) {
    return t != Type::f32 && t != Type::f64;
}

std::string_view name_of(Type t) {
    for (const TypeName& n : kTypes) {
        if (n.type == t) return n.name;
    }
    return "?";
}

// The range of an integer type (every PLY value, integer or not, fits a double exactly).
void range_of(Type t, double& low, double& high) {
    switch (t) {
        case Type::i8:
            low = -128, high = 127;
            return;
        case Type::u8:
            low = 0, high = 255;
            return;
        case Type::i16:
            low = -32768, high = 32767;
            return;
        case Type::u16:
            low = 0, high = 65535;
            return;
        case Type::i32:
            low = -2147483648.0, high = 2147483647.0;
            return;
        case Type::u32:
            low = 0, high = 4294967295.0;
            return;
        default:
            low = -std::numeric_limits<double>::infinity(), high = -low;
            return;
    }
}

struct Property {
    std::string name;
    Type type = Type::f32;  // of the value, or of each item of a list
    bool list = false;
    Type count_type = Type::u8;
    int line = 0;
};

struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> properties;
    int line = 0;
};

enum class Format { ascii, little_endian, big_endian };

struct Header {
    Format format = Format::ascii;
    std::vector<Element> elements;
    std::size_t data = 0;      // offset of the first byte after the end_header line
    int data_line = 0;         // the line that starts there
    std::vector<int> skipped;  // lines of unknown words before the first element
};

// A word as a message quotes it: cut short when long.
std::string quoted(std::string_view word) {
    constexpr std::size_t kMost = 40;
    std::string q = "'";
    q.append(word.substr(0, kMost));
    q += word.size() > kMost ? "...'" : "'";
    return q;
}

std::string counted(std::uint64_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

PlyError at_line(int line, const std::string& what) {
    return {line, -1, "line " + std::to_string(line) + ": " + what};
}

PlyError at_byte(std::size_t offset, const std::string& what) {
    return {0, static_cast<std::int64_t>(offset), "byte " + std::to_string(offset) + ": " + what};
}

bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

std::vector<std::string_view> words_of(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_blank(line[i]))
            ++i;
        const std::size_t first = i;
        while (i < line.size() && !is_blank(line[i]))
            ++i;
        if (i > first) words.push_back(line.substr(first, i - first));
    }
    return words;
}

std::optional<Type> type_named(std::string_view name) {
    for (const TypeName& n : kTypes) {
        if (n.name == name) return n.type;
    }
    return std::nullopt;
}

std::string unknown_type(std::string_view name) {
    return "unknown type " + quoted(name) +
           " (expected char, uchar, short, ushort, int, uint, float, double, or int8 ... float64)";
}

Expected<Header, PlyError> read_header(std::string_view bytes) {
    Header h;
    std::size_t at = 0;
    int line = 0;
    bool have_format = false;
    while (true) {
        if (at >= bytes.size()) {
            if (line == 0) return Unexpected{at_line(1, "the file is empty, not PLY")};
            return Unexpected{at_line(line, "the file ends in the header (no end_header)")};
        }
        const std::size_t end = bytes.find('\n', at);
        const std::string_view text =
            bytes.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
        at = end == std::string_view::npos ? bytes.size() : end + 1;
        ++line;
        const std::vector<std::string_view> w = words_of(text);
        if (line == 1) {
            if (w.size() != 1 || w[0] != "ply") {
                return Unexpected{at_line(1, "not a PLY file (its first line must be 'ply')")};
            }
            continue;
        }
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
        const std::string_view key = w[0];
        if (key == "format") {
            if (have_format) return Unexpected{at_line(line, "format: given twice")};
            if (w.size() != 3) {
                return Unexpected{
                    at_line(line,
                            "format: expected 'format ascii|binary_little_endian|binary_big_endian "
                            "1.0'")};
            }
            if (w[1] == "ascii") {
                h.format = Format::ascii;
            } else if (w[1] == "binary_little_endian") {
                h.format = Format::little_endian;
            } else if (w[1] == "binary_big_endian") {
                h.format = Format::big_endian;
            } else {
                return Unexpected{at_line(line, "format: unknown format " + quoted(w[1]) +
                                                    " (expected ascii, binary_little_endian or "
                                                    "binary_big_endian)")};
            }
            if (w[2] != "1.0" && w[2] != "1") {
                return Unexpected{at_line(
                    line, "format: version " + quoted(w[2]) + " is not supported (only 1.0)")};
            }
            have_format = true;
        } else if (key == "element") {
            if (!have_format) return Unexpected{at_line(line, "element before the format line")};
            if (w.size() != 3)
                return Unexpected{at_line(line, "element: expected 'element NAME COUNT'")};
            Element e;
            e.name = std::string(w[1]);
            e.line = line;
            const auto [end_count, ec] =
                std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
            if (ec != std::errc{} || end_count != w[2].data() + w[2].size()) {
                return Unexpected{at_line(line, "element " + e.name + ": count " + quoted(w[2]) +
                                                    " is not a whole number")};
            }
            for (const Element& other : h.elements) {
                if (other.name == e.name) {
                    return Unexpected{at_line(line, "element " + e.name + ": given twice (line " +
                                                        std::to_string(other.line) + ")")};
                }
            }
            h.elements.push_back(std::move(e));
        } else if (key == "property") {
            if (h.elements.empty()) return Unexpected{at_line(line, "property before any element")};
            Property p;
            p.line = line;
            if (w.size() >= 2 && w[1] == "list") {
                if (w.size() != 5) {
                    return Unexpected{at_line(
                        line, "property: expected 'property list COUNT_TYPE ITEM_TYPE NAME'")};
                }
                p.list = true;
                p.name = std::string(w[4]);
                const auto count = type_named(w[2]), item = type_named(w[3]);
                if (!count)
                    return Unexpected{
                        at_line(line, "property " + p.name + ": " + unknown_type(w[2]))};
                if (!item)
                    return Unexpected{
                        at_line(line, "property " + p.name + ": " + unknown_type(w[3]))};
                if (!is_integer(*count)) {
                    return Unexpected{at_line(line, "property " + p.name +
                                                        ": a list's count type must be an "
                                                        "integer type, not " +
                                                        quoted(w[2]))};
                }
                p.count_type = *count;
                p.type = *item;
            } else {
                if (w.size() != 3)
                    return Unexpected{at_line(line, "property: expected 'property TYPE NAME'")};
                p.name = std::string(w[2]);
                const auto type = type_named(w[1]);
                if (!type)
                    return Unexpected{
                        at_line(line, "property " + p.name + ": " + unknown_type(w[1]))};
                p.type = *type;
            }
            Element& e = h.elements.back();
            for (const Property& other : e.properties) {
                if (other.name == p.name) {
                    return Unexpected{
                        at_line(line, "property " + p.name + ": given twice in element " + e.name +
                                          " (line " + std::to_string(other.line) + ")")};
                }
            }
            e.properties.push_back(std::move(p));
        } else if (key == "end_header") {
            if (!have_format) return Unexpected{at_line(line, "end_header before any format line")};
            h.data = at;
            h.data_line = line + 1;
            return h;
        } else if (h.elements.empty()) {
            // Some exporters write a comment without the word (Blender 2.47: "Created by ...").
            // Before the first element it cannot change how the data reads.
            h.skipped.push_back(line);
        } else {
            return Unexpected{at_line(line, "unknown header line " + quoted(key) +
                                                " (expected format, comment, obj_info, element, "
                                                "property or end_header)")};
        }
    }
}

// ---- what each property is for

enum Role : std::uint8_t { kSkip, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kIndices };

struct Layout {
    int vertex = -1, face = -1;            // element numbers
    std::vector<std::vector<Role>> roles;  // per element, per property
    bool normals = false, uvs = false;
};

int find(const Element& e, std::string_view name) {
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
        if (e.properties[i].name == name) return static_cast<int>(i);
    }
    return -1;
}

Expected<Layout, PlyError> lay_out(const Header& h, std::vector<SceneWarning>& warnings) {
    Layout layout;
    if (!h.skipped.empty()) {
        warnings.push_back({"", "line " + std::to_string(h.skipped[0]) + ": " +
                                    counted(h.skipped.size(), "header line", "header lines") +
                                    " of no known keyword skipped, as comments"});
    }
    layout.roles.resize(h.elements.size());
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const Element& e = h.elements[ei];
        layout.roles[ei].assign(e.properties.size(), kSkip);
        if (e.name == "vertex") layout.vertex = static_cast<int>(ei);
        if (e.name == "face") layout.face = static_cast<int>(ei);
    }
    auto scalar = [&](const Element& e, int p) -> std::optional<PlyError> {
        if (!e.properties[p].list) return std::nullopt;
        return at_line(e.properties[p].line, "property " + e.properties[p].name + " of " + e.name +
                                                 " must not be a list");
    };
    if (layout.vertex >= 0) {
        const Element& e = h.elements[layout.vertex];
        std::vector<Role>& roles = layout.roles[layout.vertex];
        const Role xyz[3] = {kX, kY, kZ};
        const char* names[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; ++k) {
            const int p = find(e, names[k]);
            if (p < 0) {
                return Unexpected{
                    at_line(e.line, std::string("element vertex has no property ") + names[k])};
            }
            if (auto problem = scalar(e, p)) return Unexpected{*problem};
            roles[p] = xyz[k];
        }
        const int nx = find(e, "nx"), ny = find(e, "ny"), nz = find(e, "nz");
        if (nx >= 0 && ny >= 0 && nz >= 0) {
            for (const int p : {nx, ny, nz}) {
                if (auto problem = scalar(e, p)) return Unexpected{*problem};
            }
            roles[nx] = kNx, roles[ny] = kNy, roles[nz] = kNz;
            layout.normals = true;
        }
        const std::pair<const char*, const char*> pairs[] = {
            {"s", "t"}, {"u", "v"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
        for (const auto& [un, vn] : pairs) {
            const int u = find(e, un), v = find(e, vn);
            if (u < 0 || v < 0) continue;
            for (const int p : {u, v}) {
                if (auto problem = scalar(e, p)) return Unexpected{*problem};
            }
            roles[u] = kU, roles[v] = kV;
            layout.uvs = true;
            break;
        }
    }
    if (layout.face >= 0) {
        const Element& e = h.elements[layout.face];
        int p = find(e, "vertex_indices");
        if (p < 0) p = find(e, "vertex_index");
        if (p < 0) {
            return Unexpected{at_line(e.line, "element face has no vertex_indices list")};
        }
        const Property& indices = e.properties[p];
        if (!indices.list || !is_integer(indices.type)) {
            return Unexpected{at_line(
                indices.line, "property " + indices.name + " must be a list of an integer type")};
        }
        layout.roles[layout.face][p] = kIndices;
        if (layout.vertex < 0 && e.count > 0) {
            return Unexpected{at_line(e.line, "faces but no vertex element")};
        }
    }
    // Everything else is read past, and said so.
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const Element& e = h.elements[ei];
        if (static_cast<int>(ei) != layout.vertex && static_cast<int>(ei) != layout.face) {
            warnings.push_back({"", "line " + std::to_string(e.line) + ": element " + e.name +
                                        " (" + std::to_string(e.count) + " of them) skipped"});
            continue;
        }
        std::string skipped;
        int first = 0;
        for (std::size_t p = 0; p < e.properties.size(); ++p) {
            if (layout.roles[ei][p] != kSkip) continue;
            if (skipped.empty()) first = e.properties[p].line;
            skipped += (skipped.empty() ? "" : ", ") + e.properties[p].name;
        }
        if (!skipped.empty()) {
            warnings.push_back({"", "line " + std::to_string(first) + ": " + e.name +
                                        " properties skipped: " + skipped});
        }
    }
    if (layout.vertex >= 0 &&
        h.elements[layout.vertex].count > std::uint64_t{Mesh::kNoNormals} - 1) {
        return Unexpected{at_line(h.elements[layout.vertex].line,
                                  "element vertex: more vertices than a mesh holds (4294967294)")};
    }
    return layout;
}

// ---- the data, as text or as binary

enum class Read { ok, end, bad };

// ASCII data: an element a line, its values words of that line.
class AsciiSource {
  public:
    AsciiSource(std::string_view bytes, std::size_t at, int line)
        : bytes_(bytes), at_(at), next_line_(line) {}

    // Moves to the next line that holds a word; false at the end of the data.
    bool begin_item() {
        while (at_ < bytes_.size()) {
            const std::size_t end = bytes_.find('\n', at_);
            line_text_ = bytes_.substr(
                at_, end == std::string_view::npos ? std::string_view::npos : end - at_);
            at_ = end == std::string_view::npos ? bytes_.size() : end + 1;
            line_ = next_line_++;
            word_at_ = 0;
            if (skip_blanks()) return true;
        }
        return false;
    }

    Read value(Type type, double& out) {
        if (!skip_blanks()) return Read::end;
        const std::size_t first = word_at_;
        while (word_at_ < line_text_.size() && !is_blank(line_text_[word_at_]))
            ++word_at_;
        word_ = line_text_.substr(first, word_at_ - first);
        const char* begin = word_.data();
        const char* end = begin + word_.size();
        if (begin != end && *begin == '+') ++begin;
        std::from_chars_result r;
        if (is_integer(type)) {
            long long integer = 0;
            r = std::from_chars(begin, end, integer);
            out = static_cast<double>(integer);
            if (r.ec != std::errc{} || r.ptr != end) return Read::bad;
            double low, high;
            range_of(type, low, high);
            if (out < low || out > high) return Read::bad;
        } else {
            r = std::from_chars(begin, end, out);
            if (r.ec == std::errc::result_out_of_range && r.ptr == end) {
                out = 0;  // too small for a double; one too large reads as not finite below
                for (const char* c = begin; c != end; ++c) {
                    if (*c == 'e' || *c == 'E') {
                        if (c + 1 != end && c[1] != '-') out = HUGE_VAL;
                        break;
                    }
                }
                return Read::ok;
            }
            if (r.ec != std::errc{} || r.ptr != end) return Read::bad;
        }
        return Read::ok;
    }

    // Skips `count` values of `type`.
    Read skip(Type type, std::uint64_t count) {
        double ignored;
        for (std::uint64_t k = 0; k < count; ++k) {
            const Read r = value(type, ignored);
            if (r != Read::ok) return r;
        }
        return Read::ok;
    }

    bool end_item() { return !skip_blanks(); }

    PlyError problem(const std::string& what) const { return at_line(line_, what); }
    PlyError item_problem(const std::string& what) const { return at_line(line_, what); }
    std::string bad_value(Type type) const {
        return "expected " + std::string(is_integer(type) ? "an integer" : "a number") +
               " of type " + std::string(name_of(type)) + ", found " + quoted(word_);
    }
    std::string ended() const { return "the line ends"; }
    PlyError ended_in(const std::string& what) const {
        return at_line(std::max(1, next_line_ - 1), "the file ends " + what);
    }

    // What follows the last element: lines that hold a word.
    void trailing(std::vector<SceneWarning>& warnings) {
        std::uint64_t lines = 0;
        int first = 0;
        while (begin_item()) {
            if (lines++ == 0) first = line_;
        }
        if (lines > 0) {
            warnings.push_back({"", "line " + std::to_string(first) + ": " + std::to_string(lines) +
                                        " lines after the last element ignored"});
        }
    }

  private:
    bool skip_blanks() {
        while (word_at_ < line_text_.size() && is_blank(line_text_[word_at_]))
            ++word_at_;
        return word_at_ < line_text_.size();
    }

    std::string_view bytes_;
    std::size_t at_;
    int next_line_;
    int line_ = 0;
    std::string_view line_text_;
    std::size_t word_at_ = 0;
    std::string_view word_;
};

// Binary data: values back to back in the file's byte order.
class BinarySource {
  public:
    BinarySource(std::string_view bytes, std::size_t at, bool big)
        : bytes_(bytes), at_(at), big_(big) {}

    bool begin_item() {
        item_at_ = at_;
        return at_ < bytes_.size();
    }

    Read value(Type type, double& out) {
        const std::size_t n = size_of(type);
        value_at_ = at_;
        if (bytes_.size() - at_ < n) return Read::end;
        unsigned char b[8];
        std::memcpy(b, bytes_.data() + at_, n);
        at_ += n;
        if (big_) std::reverse(b, b + n);  // to little endian, as x86 and ARM hold values
        switch (type) {
            case Type::i8:
                out = static_cast<std::int8_t>(b[0]);
                break;
            case Type::u8:
                out = b[0];
                break;
            case Type::i16:
                out = load<std::int16_t>(b);
                break;
            case Type::u16:
                out = load<std::uint16_t>(b);
                break;
            case Type::i32:
                out = load<std::int32_t>(b);
                break;
            case Type::u32:
                out = load<std::uint32_t>(b);
                break;
            case Type::f32:
                out = load<float>(b);
                break;
            case Type::f64:
                out = load<double>(b);
                break;
        }
        return Read::ok;
    }

    Read skip(Type type, std::uint64_t count) {
        value_at_ = at_;
        const std::uint64_t n = size_of(type);
        if (count > (bytes_.size() - at_) / n) return Read::end;
        at_ += static_cast<std::size_t>(count * n);
        return Read::ok;
    }

    bool end_item() const { return true; }

    PlyError problem(const std::string& what) const { return at_byte(value_at_, what); }
    PlyError item_problem(const std::string& what) const { return at_byte(item_at_, what); }
    std::string bad_value(Type) const { return "unreadable value"; }
    std::string ended() const {
        return "the file ends (" + std::to_string(bytes_.size() - value_at_) + " bytes left)";
    }
    PlyError ended_in(const std::string& what) const {
        return at_byte(bytes_.size(), "the file ends " + what);
    }

    void trailing(std::vector<SceneWarning>& warnings) const {
        if (at_ < bytes_.size()) {
            warnings.push_back({"", "byte " + std::to_string(at_) + ": " +
                                        std::to_string(bytes_.size() - at_) +
                                        " bytes after the last element ignored"});
        }
    }

  private:
    template <class T>
    static T load(const unsigned char* b) {
        static_assert(std::endian::native == std::endian::little);
        T t;
        std::memcpy(&t, b, sizeof t);
        return t;
    }

    std::string_view bytes_;
    std::size_t at_;
    bool big_;
    std::size_t value_at_ = 0, item_at_ = 0;
};

// What the data holds for the mesh, before it is assembled.
struct Raw {
    std::vector<Vec3> positions, normals;
    std::vector<std::array<double, 2>> uvs;
    std::vector<std::uint32_t> indices;  // every face's corners, face after face
    std::vector<std::uint32_t> sizes;    // every face's number of corners
};

template <class Source>
std::optional<PlyError> read_data(Source& src, const Header& h, const Layout& layout, Raw& raw,
                                  std::size_t data_bytes) {
    const std::uint64_t vertices = layout.vertex >= 0 ? h.elements[layout.vertex].count : 0;
    // Reserve no more than the data could hold (a count in the header can be anything).
    const auto reserve = [&](auto& v, std::uint64_t count) {
        v.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(count, data_bytes / 4 + 1)));
    };
    if (layout.vertex >= 0) {
        reserve(raw.positions, vertices);
        if (layout.normals) reserve(raw.normals, vertices);
        if (layout.uvs) reserve(raw.uvs, vertices);
    }
    if (layout.face >= 0) {
        reserve(raw.sizes, h.elements[layout.face].count);
        reserve(raw.indices, 3 * h.elements[layout.face].count);
    }
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const Element& e = h.elements[ei];
        const std::vector<Role>& roles = layout.roles[ei];
        const bool is_vertex = static_cast<int>(ei) == layout.vertex;
        if (e.properties.empty()) continue;  // items of no data: nothing to read
        for (std::uint64_t i = 0; i < e.count; ++i) {
            // Messages are made only when needed: a string a value would cost more than reading.
            const auto item = [&] { return e.name + " " + std::to_string(i); };
            if (!src.begin_item()) {
                return src.ended_in("after " + std::to_string(i) + " of " +
                                    std::to_string(e.count) + " " + e.name + " elements");
            }
            Vec3 position, normal;
            std::array<double, 2> uv{};
            for (std::size_t p = 0; p < e.properties.size(); ++p) {
                const Property& prop = e.properties[p];
                const auto where = [&] { return item() + ": " + prop.name + ": "; };
                auto failed = [&](Read r, Type type) {
                    return src.problem(where() +
                                       (r == Read::end ? src.ended() : src.bad_value(type)));
                };
                double x = 0;
                if (!prop.list) {
                    if (const Read r = src.value(prop.type, x); r != Read::ok)
                        return failed(r, prop.type);
                    switch (roles[p]) {
                        case kX:
                            position.x = x;
                            break;
                        case kY:
                            position.y = x;
                            break;
                        case kZ:
                            position.z = x;
                            break;
                        case kNx:
                            normal.x = x;
                            break;
                        case kNy:
                            normal.y = x;
                            break;
                        case kNz:
                            normal.z = x;
                            break;
                        case kU:
                            uv[0] = x;
                            break;
                        case kV:
                            uv[1] = x;
                            break;
                        default:
                            break;
                    }
                    continue;
                }
                double count = 0;
                if (const Read r = src.value(prop.count_type, count); r != Read::ok) {
                    return failed(r, prop.count_type);
                }
                if (count < 0) {
                    return src.problem(where() + "a list of " +
                                       std::to_string(static_cast<long long>(count)) + " items");
                }
                const auto n = static_cast<std::uint64_t>(count);
                if (roles[p] != kIndices) {
                    if (const Read r = src.skip(prop.type, n); r != Read::ok)
                        return failed(r, prop.type);
                    continue;
                }
                raw.sizes.push_back(static_cast<std::uint32_t>(n));  // a count type holds 2^32 - 1
                for (std::uint64_t k = 0; k < n; ++k) {
                    if (const Read r = src.value(prop.type, x); r != Read::ok)
                        return failed(r, prop.type);
                    if (x < 0 || x >= static_cast<double>(vertices)) {
                        return src.problem(
                            where() + "index " + std::to_string(static_cast<long long>(x)) +
                            " is out of range (" + std::to_string(vertices) + " vertices)");
                    }
                    raw.indices.push_back(static_cast<std::uint32_t>(x));
                }
            }
            if (!src.end_item()) {
                return src.item_problem(item() + ": more values than its " +
                                        std::to_string(e.properties.size()) + " properties");
            }
            if (is_vertex) {
                raw.positions.push_back(position);
                if (layout.normals) raw.normals.push_back(normal);
                if (layout.uvs) raw.uvs.push_back(uv);
            }
        }
    }
    return std::nullopt;
}

// The mesh from what was read: faces into triangles, unusable normals and texture coordinates
// left off their triangles.
Mesh assemble(Raw& raw, const Layout& layout, std::vector<SceneWarning>& warnings) {
    Mesh mesh;
    constexpr std::uint32_t kNo = Mesh::kNoNormals;
    // Vertices that are not finite (scanners write NaN where they saw nothing) are left out,
    // with the faces that use them; the rest are numbered anew.
    std::vector<std::uint32_t> renumbered;
    std::uint64_t bad_vertices = 0;
    std::size_t first_bad_vertex = 0;
    for (std::size_t v = 0; v < raw.positions.size(); ++v) {
        if (is_finite(raw.positions[v])) continue;
        if (bad_vertices++ == 0) first_bad_vertex = v;
    }
    if (bad_vertices > 0) {
        renumbered.assign(raw.positions.size(), kNo);
        std::size_t kept = 0;
        for (std::size_t v = 0; v < raw.positions.size(); ++v) {
            if (!is_finite(raw.positions[v])) continue;
            renumbered[v] = static_cast<std::uint32_t>(kept);
            raw.positions[kept] = raw.positions[v];
            if (layout.normals) raw.normals[kept] = raw.normals[v];
            if (layout.uvs) raw.uvs[kept] = raw.uvs[v];
            ++kept;
        }
        raw.positions.resize(kept);
        if (layout.normals) raw.normals.resize(kept);
        if (layout.uvs) raw.uvs.resize(kept);
    }
    // Per vertex, its normal's index in mesh.normals, or kNo where it cannot be used.
    std::vector<std::uint32_t> normal_of, uv_of;
    std::uint64_t bad_normals = 0, bad_uvs = 0;
    std::size_t first_bad_normal = 0, first_bad_uv = 0;
    const bool all_normals =
        layout.normals && std::all_of(raw.normals.begin(), raw.normals.end(), [](const Vec3& n) {
            return is_finite(n) && n != Vec3{0, 0, 0};
        });
    if (all_normals) {
        mesh.normals = std::move(raw.normals);  // one a position, as the inline form has them
    } else if (layout.normals) {
        normal_of.resize(raw.normals.size());
        mesh.normals.reserve(raw.normals.size());
        for (std::size_t v = 0; v < raw.normals.size(); ++v) {
            const Vec3& n = raw.normals[v];
            if (!is_finite(n) || n == Vec3{0, 0, 0}) {
                if (bad_normals++ == 0) first_bad_normal = v;
                normal_of[v] = kNo;
                continue;
            }
            normal_of[v] = static_cast<std::uint32_t>(mesh.normals.size());
            mesh.normals.push_back(n);
        }
    }
    if (layout.uvs) {
        uv_of.resize(raw.uvs.size());
        mesh.uvs.reserve(raw.uvs.size());
        for (std::size_t v = 0; v < raw.uvs.size(); ++v) {
            const auto& uv = raw.uvs[v];
            if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) {
                if (bad_uvs++ == 0) first_bad_uv = v;
                uv_of[v] = kNo;
                continue;
            }
            uv_of[v] = static_cast<std::uint32_t>(mesh.uvs.size());
            mesh.uvs.push_back(uv);
        }
    }
    FaceTriangulator triangulator;
    std::vector<Vec3> points;
    std::uint64_t dropped = 0, fanned = 0, flat = 0, untextured = 0, lost = 0;
    std::size_t first_dropped = 0;
    std::size_t triangles = 0;
    for (const std::uint32_t n : raw.sizes)
        triangles += n >= 3 ? n - 2 : 0;
    mesh.triangles.reserve(triangles);
    if (layout.normals && !all_normals) mesh.normal_indices.reserve(triangles);
    if (layout.uvs) mesh.uv_indices.reserve(triangles);
    std::size_t at = 0;
    for (std::size_t f = 0; f < raw.sizes.size(); ++f) {
        const std::size_t n = raw.sizes[f];
        std::uint32_t* corner = raw.indices.data() + at;
        at += n;
        if (n < 3) {
            if (dropped++ == 0) first_dropped = f;
            continue;
        }
        if (bad_vertices > 0) {
            bool uses_bad = false;
            for (std::size_t k = 0; k < n; ++k) {
                corner[k] = renumbered[corner[k]];
                if (corner[k] == kNo) uses_bad = true;
            }
            if (uses_bad) {
                ++lost;
                continue;
            }
        }
        const std::size_t first_triangle = mesh.triangles.size();
        if (n == 3) {
            mesh.triangles.push_back({corner[0], corner[1], corner[2]});
        } else {
            if (n > kMaxEarClipCorners) ++fanned;
            points.clear();
            for (std::size_t k = 0; k < n; ++k)
                points.push_back(raw.positions[corner[k]]);
            for (const auto& t : triangulator.triangulate(points))
                mesh.triangles.push_back({corner[t[0]], corner[t[1]], corner[t[2]]});
        }
        for (std::size_t t = first_triangle; t < mesh.triangles.size(); ++t) {
            const Index3& tri = mesh.triangles[t];
            if (layout.normals && !all_normals) {
                Index3 ni{normal_of[tri[0]], normal_of[tri[1]], normal_of[tri[2]]};
                if (ni[0] == kNo || ni[1] == kNo || ni[2] == kNo) {
                    ni = {kNo, kNo, kNo};
                    ++flat;
                }
                mesh.normal_indices.push_back(ni);
            }
            if (layout.uvs) {
                Index3 ui{uv_of[tri[0]], uv_of[tri[1]], uv_of[tri[2]]};
                if (ui[0] == kNo || ui[1] == kNo || ui[2] == kNo) {
                    ui = {kNo, kNo, kNo};
                    ++untextured;
                }
                mesh.uv_indices.push_back(ui);
            }
        }
    }
    mesh.positions = std::move(raw.positions);
    if (bad_vertices > 0) {
        warnings.push_back({"", counted(bad_vertices, "vertex", "vertices") +
                                    " not finite left out (the first: vertex " +
                                    std::to_string(first_bad_vertex) + "), and " +
                                    counted(lost, "face", "faces") + " that use them"});
    }
    if (dropped > 0) {
        warnings.push_back({"", counted(dropped, "face", "faces") +
                                    " of fewer than 3 corners dropped (the first: face " +
                                    std::to_string(first_dropped) + ")"});
    }
    if (fanned > 0) {
        warnings.push_back({"", counted(fanned, "face", "faces") + " of more than " +
                                    std::to_string(kMaxEarClipCorners) +
                                    " corners split as a fan, not on their plane"});
    }
    if (bad_normals > 0) {
        warnings.push_back({"", counted(bad_normals, "vertex normal", "vertex normals") +
                                    " of zero length or not finite (the first: vertex " +
                                    std::to_string(first_bad_normal) +
                                    "): " + counted(flat, "triangle", "triangles") +
                                    " that use them shade with their geometric normal"});
    }
    if (bad_uvs > 0) {
        warnings.push_back({"", counted(bad_uvs, "texture coordinate", "texture coordinates") +
                                    " not finite (the first: vertex " +
                                    std::to_string(first_bad_uv) +
                                    "): " + counted(untextured, "triangle", "triangles") +
                                    " that use them are untextured"});
    }
    return mesh;
}

}  // namespace

Expected<Mesh, PlyError> read_ply(std::string_view bytes, std::vector<SceneWarning>& warnings) {
    auto header = read_header(bytes);
    if (!header) return Unexpected{header.error()};
    const Header& h = *header;
    auto layout = lay_out(h, warnings);
    if (!layout) return Unexpected{layout.error()};
    Raw raw;
    const std::size_t data_bytes = bytes.size() - h.data;
    std::optional<PlyError> problem;
    if (h.format == Format::ascii) {
        AsciiSource src(bytes, h.data, h.data_line);
        problem = read_data(src, h, *layout, raw, data_bytes);
        if (!problem) src.trailing(warnings);
    } else {
        BinarySource src(bytes, h.data, h.format == Format::big_endian);
        problem = read_data(src, h, *layout, raw, data_bytes);
        if (!problem) src.trailing(warnings);
    }
    if (problem) return Unexpected{*problem};
    if (layout->vertex < 0) warnings.push_back({"", "no vertex element: the mesh is empty"});
    if (layout->face < 0 && layout->vertex >= 0) {
        warnings.push_back({"", "no face element (points only): the mesh has no triangles"});
    }
    return assemble(raw, *layout, warnings);
}

}  // namespace tessera::detail
