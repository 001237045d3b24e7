// NFF text into a Scene (docs/nff.md), and the SPD test procedure. An entity begins a line and
// takes its numbers from the words that follow, on any lines, as the SPD's own readnff.c does:
// the SPD generators write a cone's eight numbers on one line, the NFF document on three.
#include "tessera/nff.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "core/polygon.h"
#include "core/portable_math.h"
#include "tessera/scene_json.h"
#include "tessera/validate.h"

namespace tessera {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Sides of the polygon a cone's circles become: the silhouette then lies within
// 1 - cos(180/32 degrees) = 0.5% of the radius of a true circle, under a pixel and a half even
// for a cone as wide as a 512-pixel image, and the smooth normals hide the facets in between.
constexpr int kConeSegments = 32;

// arctangent from + - * / and sqrt only, as portable_math.h builds its functions: the angle
// conversions decide the camera, and glibc's atan has CPU-dependent variants that may round
// differently, which would make one NFF file give different pixels on different machines.
double portable_atan(double x) {
    if (x != x) return x;
    const bool negative = x < 0;
    if (negative) x = -x;
    const bool inverted = x > 1;
    if (inverted) x = 1 / x;  // atan x = pi/2 - atan(1/x)
    double offset = 0;
    // atan x = pi/6 + atan((sqrt(3) x - 1) / (x + sqrt(3))) takes x in (tan 15deg, 1] into
    // [-tan 15deg, tan 15deg], where the series below needs 15 terms for full precision.
    constexpr double kTan15Degrees = 0.26794919243112270;
    if (x > kTan15Degrees) {
        const double root3 = std::sqrt(3.0);  // IEEE sqrt is correctly rounded everywhere
        x = (root3 * x - 1) / (x + root3);
        offset = kPi / 6;
    }
    const double x2 = x * x;
    double power = x, sum = x;
    for (int n = 1; n <= 15; ++n) {
        power *= -x2;
        sum += power / (2 * n + 1);
    }
    double angle = offset + sum;
    if (inverted) angle = kPi / 2 - angle;
    return negative ? -angle : angle;
}

double tan_degrees(double degrees) {
    double s, c;
    detail::portable_sincos_degrees(degrees, s, c);
    return s / c;
}

double atan_degrees(double x) {
    return portable_atan(x) * (180 / kPi);
}

bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

bool is_space(char c) {
    return is_blank(c) || c == '\n';
}

constexpr std::string_view kEntities[] = {"v", "b", "l", "f", "c", "s", "p", "pp"};
constexpr std::string_view kViewKeys[] = {"from", "at", "up", "angle", "hither", "resolution"};

template <std::size_t N>
int index_in(std::string_view word, const std::string_view (&list)[N]) {
    for (std::size_t i = 0; i < N; ++i) {
        if (list[i] == word) return static_cast<int>(i);
    }
    return -1;
}

// A user's word in a message: quoted, and cut short so that a binary file cannot flood it.
std::string quote(std::string_view word) {
    constexpr std::size_t kMost = 40;
    std::string q = "'";
    q += word.substr(0, kMost);
    if (word.size() > kMost) q += "...";
    q += '\'';
    return q;
}

// One line that holds at least one word: its number and its words, comment cut off.
struct Line {
    int number = 0;
    std::vector<std::string_view> words;
};

// The lines of the text that hold words; blank and comment-only lines are skipped.
class Lines {
  public:
    explicit Lines(std::string_view text) : text_(text) {}

    bool next(Line& line) {
        while (pos_ < text_.size()) {
            std::size_t end = text_.find('\n', pos_);
            if (end == std::string_view::npos) end = text_.size();
            std::string_view content = text_.substr(pos_, end - pos_);
            pos_ = end + 1;
            ++number_;
            if (const std::size_t hash = content.find('#'); hash != std::string_view::npos) {
                content = content.substr(0, hash);
            }
            line.words.clear();
            std::size_t i = 0;
            while (true) {
                while (i < content.size() && is_blank(content[i]))
                    ++i;
                if (i == content.size()) break;
                std::size_t j = i;
                while (j < content.size() && !is_blank(content[j]))
                    ++j;
                line.words.push_back(content.substr(i, j - i));
                i = j;
            }
            if (!line.words.empty()) {
                line.number = number_;
                return true;
            }
        }
        return false;
    }

  private:
    std::string_view text_;
    std::size_t pos_ = 0;
    int number_ = 0;
};

// The words of the text one at a time, each with its line; a word knows whether it begins
// its line, since an entity keyword there ends the numbers of the entity before.
class Tokens {
  public:
    explicit Tokens(std::string_view text) : lines_(text) {}

    // Whether a word is left; the others are valid only after it returned true.
    bool more() {
        while (i_ >= line_.words.size()) {
            if (!lines_.next(line_)) {
                line_.words.clear();
                i_ = 0;
                return false;
            }
            i_ = 0;
        }
        return true;
    }
    std::string_view peek() const { return line_.words[i_]; }
    int line() const { return line_.number; }
    bool line_start() const { return i_ == 0; }
    void advance() { ++i_; }
    // Words after the last one taken on its line (none once the file has ended).
    std::size_t left_on_line() const { return line_.words.size() - i_; }

  private:
    Lines lines_;
    Line line_;
    std::size_t i_ = 0;
};

// Thrown inside the reader with the error it stops at; parse_nff() returns it.
struct Refusal {
    SceneError error;
};

SceneError nff_error(ErrorCode code, int line, std::string_view entity, std::string_view what) {
    SceneError e;
    e.code = code;
    e.line = line;
    e.message = "line " + std::to_string(line) + " (" + std::string(entity) + "): ";
    e.message += what;
    return e;
}

[[noreturn]] void fail(int line, std::string_view entity, std::string_view what,
                       ErrorCode code = ErrorCode::malformed_nff) {
    throw Refusal{nff_error(code, line, entity, what)};
}

// Which vertex of a polygon a line holds, for messages: built only when one is needed,
// since a file has tens of thousands of vertex lines.
struct Vertex {
    int index = 0;  // 1-based; 0: not a vertex line
    int of = 0;
    std::string prefix() const {
        if (index == 0) return {};
        return "vertex " + std::to_string(index) + " of " + std::to_string(of) + ": ";
    }
};

// Where a value of the Scene came from, for naming the line when validate() refuses it.
struct Origin {
    int line = 0;
    std::string_view entity;
};

// Field names of the `f` line, by the material key that validate() names.
std::string material_field(std::string_view key) {
    if (key == "diffuse") return "Kd";
    if (key == "specular" || key == "reflectivity") return "Ks";
    if (key == "shininess") return "Shine";
    if (key == "transparency") return "T";
    return std::string(key);  // color (its components come as r, g, b), ior
}

std::string_view component(std::string_view index, bool colour) {
    if (index == "0") return colour ? "r" : "x";
    if (index == "1") return colour ? "g" : "y";
    return colour ? "b" : "z";
}

std::vector<std::string_view> pointer_tokens(std::string_view pointer) {
    std::vector<std::string_view> tokens;
    std::size_t start = 1;  // after the leading '/'
    while (start <= pointer.size() && !pointer.empty()) {
        const std::size_t slash = std::min(pointer.find('/', start), pointer.size());
        tokens.push_back(pointer.substr(start, slash - start));
        start = slash + 1;
    }
    return tokens;
}

std::size_t to_index(std::string_view token) {
    std::size_t i = 0;
    std::from_chars(token.data(), token.data() + token.size(), i);
    return i;
}

// Material values as a key, so that a repeated `f` line reuses its material and a run of
// triangles stays one mesh across it.
using MaterialKey = std::array<double, 9>;

MaterialKey key_of(const Material& m) {
    return {m.color.x,   m.color.y,      m.color.z,      m.diffuse, m.specular,
            m.shininess, m.reflectivity, m.transparency, m.ior};
}

class Reader {
  public:
    explicit Reader(std::string_view text) : tokens_(text) {}

    ValidScene read() {
        while (tokens_.more()) {
            const std::string_view word = tokens_.peek();
            const int line = tokens_.line();
            last_line_ = line;
            tokens_.advance();
            entity(word, line);
        }
        finish();
        auto valid = validated(std::move(scene_));  // on a broken rule scene_ stays, to locate it
        if (!valid) throw Refusal{located(valid.error())};
        return std::move(valid).value();
    }

  private:
    void entity(std::string_view word, int line) {
        if (word == "v") return view(line);
        if (word == "b") return background(line);
        if (word == "l") return light(line);
        if (word == "f") return material(line);
        if (word == "c") return cone(line);
        if (word == "s") return sphere(line);
        if (word == "p") return polygon(line, false);
        if (word == "pp") return polygon(line, true);
        if (index_in(word, kViewKeys) >= 0) {
            fail(line, word, "belongs to a view: allowed only in the lines right after a 'v'");
        }
        fail(line, word.substr(0, 40), "unknown entity (expected v, b, l, f, c, s, p or pp)");
    }

    // ---- reading numbers

    // A finite double spelled exactly by `word` (from_chars: streams are far too slow for a
    // file of 37,000 lines to read in milliseconds).
    static double number(std::string_view word, int line, std::string_view entity, Vertex vertex) {
        const char* first = word.data();
        const char* last = first + word.size();
        if (first != last && *first == '+' && first + 1 != last && first[1] != '-') ++first;
        double out = 0;
        const auto [end, ec] = std::from_chars(first, last, out);
        if (ec == std::errc::result_out_of_range && end == last) {
            // from_chars refuses underflow as well as overflow; strtod tells them apart.
            out = std::strtod(std::string(first, last).c_str(), nullptr);
        } else if (ec != std::errc() || end != last) {
            fail(line, entity, vertex.prefix() + quote(word) + " is not a number");
        }
        if (!std::isfinite(out)) {
            fail(line, entity, vertex.prefix() + quote(word) + " is not a finite number");
        }
        return out;
    }

    // The words of one group of numbers, at most `most`: they run on over line ends and stop at
    // the end of the file or at a keyword that begins a line (the next entity or view line).
    // last_line_ follows the last word taken, where a missing number is then reported.
    std::size_t gather(std::size_t most) {
        std::size_t n = 0;
        while (n < most && tokens_.more()) {
            const std::string_view word = tokens_.peek();
            if (tokens_.line_start() &&
                (index_in(word, kEntities) >= 0 || index_in(word, kViewKeys) >= 0)) {
                break;
            }
            words_[n] = word;
            word_lines_[n] = last_line_ = tokens_.line();
            ++n;
            tokens_.advance();
        }
        return n;
    }

    static std::string expected(std::size_t count, std::string_view what, std::size_t found,
                                Vertex vertex) {
        return vertex.prefix() + "expected " + std::to_string(count) +
               (count == 1 ? " number (" : " numbers (") + std::string(what) + "), found " +
               std::to_string(found);
    }

    // An entity ends with the line of its last number: words after it there are numbers too
    // many, counted with the group they follow ("x y z radius", `found` of `count`).
    void nothing_left(std::size_t count, std::size_t found, std::string_view entity,
                      std::string_view what, Vertex vertex = {}) {
        if (const std::size_t left = tokens_.left_on_line()) {
            fail(last_line_, entity, expected(count, what, found + left, vertex));
        }
    }

    // The `count` numbers of a group into `out`; `what` names them in the message when there
    // are fewer, or more where `last` (the group ends its entity) ("x y z radius").
    void numbers(std::size_t count, double* out, std::string_view entity, std::string_view what,
                 bool last, Vertex vertex = {}) {
        const std::size_t found = gather(count);
        if (found != count) fail(last_line_, entity, expected(count, what, found, vertex));
        if (last) nothing_left(count, found, entity, what, vertex);
        parse(count, out, entity, vertex);
    }

    void parse(std::size_t count, double* out, std::string_view entity, Vertex vertex = {}) {
        for (std::size_t i = 0; i < count; ++i)
            out[i] = number(words_[i], word_lines_[i], entity, vertex);
    }

    void nothing_after(int line, std::string_view entity, std::string_view next) {
        if (tokens_.left_on_line() == 0) return;
        fail(line, entity,
             "expected nothing after '" + std::string(entity) + "' (its numbers go on the " +
                 std::string(next) + "), found " + quote(tokens_.peek()));
    }

    // ---- entities

    void view(int line) {
        nothing_after(line, "v", "lines that follow it");
        if (view_line_) {
            fail(line, "v",
                 "a second view (the first is on line " + std::to_string(view_line_) + ")");
        }
        view_line_ = line;
        std::array<int, 6> seen{};  // line of each key, in kViewKeys order; 0: not given
        std::array<double, 3> from{}, at{}, up{}, resolution{};
        double angle = 0;
        bool at_end = true;
        // Each key begins a line, as an entity does; its numbers may run on over lines.
        while (tokens_.more()) {
            const int k = index_in(tokens_.peek(), kViewKeys);
            if (k < 0) {  // the next entity
                at_end = false;
                break;
            }
            const int key = last_line_ = tokens_.line();
            tokens_.advance();
            const std::string_view name = kViewKeys[k];
            if (seen[k]) {
                fail(key, name,
                     "given twice in the view (first on line " + std::to_string(seen[k]) + ")");
            }
            seen[k] = key;
            double hither = 0;
            switch (k) {
                case 0:
                    numbers(3, from.data(), name, "x y z", true);
                    break;
                case 1:
                    numbers(3, at.data(), name, "x y z", true);
                    break;
                case 2:
                    numbers(3, up.data(), name, "x y z", true);
                    break;
                case 3:
                    numbers(1, &angle, name, "degrees", true);
                    if (!(angle > 0 && angle < 180)) {
                        fail(key, name, "must be greater than 0 and less than 180 degrees",
                             ErrorCode::invalid_scene);
                    }
                    break;
                case 4:
                    numbers(1, &hither, name, "distance", true);  // read, and not used
                    break;
                default:
                    numbers(2, resolution.data(), name, "width height", true);
                    for (const double r : resolution) {
                        if (r != std::floor(r) || std::abs(r) > INT_MAX) {
                            fail(key, name, "width and height must be whole numbers of pixels");
                        }
                    }
            }
        }
        std::string missing;
        for (const int k : {0, 1, 2, 3, 5}) {  // hither is optional: it is not used
            if (seen[k]) continue;
            if (!missing.empty()) missing += ", ";
            missing += kViewKeys[k];
        }
        if (!missing.empty()) {
            fail(line, "v",
                 "the view lacks " + missing +
                     (at_end ? " (the file ends)" : " (its lines must follow the 'v')"));
        }
        from_ = {seen[0], "from"};
        at_ = {seen[1], "at"};
        up_ = {seen[2], "up"};
        angle_ = {seen[3], "angle"};
        resolution_ = {seen[5], "resolution"};
        scene_.camera.position = {from[0], from[1], from[2]};
        scene_.camera.look_at = {at[0], at[1], at[2]};
        scene_.camera.up = {up[0], up[1], up[2]};
        scene_.image.width = static_cast<int>(resolution[0]);
        scene_.image.height = static_cast<int>(resolution[1]);
        // NFF measures the angle between the centres of the outermost pixel rows; our fov
        // spans the image edge to edge, half a pixel further on each side.
        const int rows = scene_.image.height;
        scene_.camera.fov =
            rows > 1 ? 2 * atan_degrees(tan_degrees(angle / 2) * rows / (rows - 1)) : angle;
    }

    void background(int line) {
        if (background_.line) {
            fail(line, "b",
                 "a second background (the first is on line " + std::to_string(background_.line) +
                     ")");
        }
        double c[3];
        numbers(3, c, "b", "r g b", true);
        background_ = {line, "b"};
        scene_.render.background = {c[0], c[1], c[2]};
    }

    void light(int line) {
        // Up to six numbers: a seventh on the line of the sixth is one too many.
        std::size_t found = gather(6);
        if (found == 6) found += tokens_.left_on_line();
        if (found != 3 && found != 6) {
            fail(last_line_, "l",
                 "expected 3 numbers (x y z) or 6 (x y z r g b), found " + std::to_string(found));
        }
        double v[6];
        parse(found, v, "l");
        PointLight light;
        light.position = {v[0], v[1], v[2]};
        if (found == 6) {
            light.color = {v[3], v[4], v[5]};
        } else {
            uncoloured_.push_back(scene_.lights.size());
        }
        scene_.lights.push_back(light);
        light_origins_.push_back({line, "l"});
    }

    void material(int line) {
        double v[8];
        numbers(8, v, "f", "r g b Kd Ks Shine T ior", true);
        Material m;
        m.color = {v[0], v[1], v[2]};
        m.diffuse = v[3];
        m.specular = v[4];
        m.reflectivity = v[4];  // the SPD use Ks as the mirror weight too
        m.shininess = v[5];
        m.transparency = v[6];
        m.ior = v[7];
        // Values the tracer never uses, which generators write as 0 (teapot.nff: "0 0" for
        // T and ior): read as the defaults rather than refused.
        if (m.transparency == 0 && !(m.ior > 0)) m.ior = 1;
        if (m.specular == 0 && !(m.shininess > 0)) m.shininess = Material{}.shininess;
        const MaterialKey key = key_of(m);
        auto [it, added] = material_names_.try_emplace(key);
        if (added) {
            it->second = "f" + std::to_string(material_names_.size());
            scene_.materials.emplace(it->second, m);
            material_lines_.emplace(it->second, line);
        }
        current_material_ = it->second;
    }

    void sphere(int line) {
        double v[4];
        numbers(4, v, "s", "x y z radius", true);
        if (v[3] < 0) {
            fail(line, "s", "a negative radius (visible from the inside only) is not supported",
                 ErrorCode::invalid_scene);
        }
        add_object(Sphere{{v[0], v[1], v[2]}, v[3], material_ref()}, {line, "s"});
    }

    // The count of a `p` or `pp`, then its vertices (3 or 6 numbers each), then what they make:
    // a polygon where it is a valid one, else triangles of the running mesh.
    void polygon(int line, bool patch) {
        const std::string_view entity = patch ? "pp" : "p";
        if (gather(1) != 1)
            fail(last_line_, entity, "expected 1 number (the vertex count), found 0");
        const std::string_view word = words_[0];
        int count = 0;
        const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), count);
        if (ec != std::errc() || end != word.data() + word.size() || count < 3) {
            fail(word_lines_[0], entity,
                 "the vertex count must be a whole number of at least 3, found " + quote(word));
        }
        vertices_.clear();
        normals_.clear();
        const std::size_t size = patch ? 6 : 3;
        const char* what = patch ? "x y z nx ny nz" : "x y z";
        for (int k = 0; k < count; ++k) {
            const Vertex which{k + 1, count};
            const std::size_t found = gather(size);
            if (found == 0 && !tokens_.more()) {
                fail(line, entity,
                     "the file ends after " + std::to_string(k) + " of " + std::to_string(count) +
                         " vertices");
            }
            if (found == 0 && index_in(tokens_.peek(), kEntities) >= 0) {
                // The likely mistake is the count, not this line.
                fail(tokens_.line(), entity,
                     which.prefix() + "expected " + std::to_string(size) + " numbers (" + what +
                         "), found the entity " + quote(tokens_.peek()) + " (the count on line " +
                         std::to_string(line) + " is " + std::to_string(count) + ")");
            }
            if (found != size) fail(last_line_, entity, expected(size, what, found, which));
            if (k + 1 == count) nothing_left(size, found, entity, what, which);
            double v[6];
            parse(size, v, entity, which);
            vertices_.push_back({v[0], v[1], v[2]});
            if (patch) normals_.push_back({v[3], v[4], v[5]});
        }
        const Origin origin{line, entity};
        if (!patch && count > 3 && !detail::polygon_problem(vertices_)) {
            add_object(Polygon{vertices_, material_ref()}, origin);
            return;
        }
        // Triangles, as a fan from the first vertex: a patch (per the spec), a triangle, or a
        // polygon the scene format would refuse (degenerate, non-planar or self-touching, as
        // generated files contain); its zero-area triangles are dropped by the World.
        Mesh& mesh = running_mesh(origin);
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        std::vector<std::uint32_t>& normal_index = normal_index_;
        normal_index.assign(vertices_.size(), Mesh::kNoNormals);
        for (std::size_t k = 0; k < vertices_.size(); ++k) {
            mesh.positions.push_back(vertices_[k]);
            if (patch && normals_[k] != Vec3{0, 0, 0}) {
                normal_index[k] = static_cast<std::uint32_t>(mesh.normals.size());
                mesh.normals.push_back(normals_[k]);
            }
        }
        for (std::uint32_t k = 1; k + 1 < vertices_.size(); ++k) {
            mesh.triangles.push_back({base, base + k, base + k + 1});
            const Index3 n{normal_index[0], normal_index[k], normal_index[k + 1]};
            // A corner without a usable normal makes the whole triangle flat.
            const bool smooth = std::none_of(n.begin(), n.end(),
                                             [](std::uint32_t i) { return i == Mesh::kNoNormals; });
            mesh.normal_indices.push_back(
                smooth ? n : Index3{Mesh::kNoNormals, Mesh::kNoNormals, Mesh::kNoNormals});
        }
    }

    // An open cone or cylinder as a ring of kConeSegments quads (triangles where a radius is 0)
    // with the true surface normals at the vertices, counter-clockwise seen from outside.
    void cone(int line) {
        double ends[2][4];
        const char* what[2] = {"base x y z radius", "apex x y z radius"};
        for (int k = 0; k < 2; ++k) {
            const std::size_t found = gather(4);
            if (found == 0 && !tokens_.more()) {
                fail(line, "c",
                     std::string("the file ends before the ") + (k == 0 ? "base" : "apex") +
                         " line");
            }
            if (found != 4) fail(last_line_, "c", expected(4, what[k], found, {}));
            if (k == 1) nothing_left(4, found, "c", what[k]);
            parse(4, ends[k], "c");
        }
        const Vec3 base{ends[0][0], ends[0][1], ends[0][2]};
        const Vec3 apex{ends[1][0], ends[1][1], ends[1][2]};
        const double rb = ends[0][3], ra = ends[1][3];
        auto refuse = [&](std::string_view why) { fail(line, "c", why, ErrorCode::invalid_scene); };
        if (rb < 0 || ra < 0) {
            refuse("a negative radius (visible from the inside only) is not supported");
        }
        if (rb == 0 && ra == 0) refuse("the base and apex radii must not both be 0");
        const Vec3 axis = apex - base;
        if (axis == Vec3{0, 0, 0}) refuse("the base and apex centres must differ");
        if (!is_finite(axis)) refuse("the base and apex centres must be a finite distance apart");

        const double height = length(axis);
        const Vec3 u = normalize(axis / max_component(abs(axis)));
        // Any unit vector across the axis, then the third making (e1, e2, u) right-handed.
        const int least = max_dimension(Vec3{1, 1, 1} - abs(u));
        Vec3 helper;
        helper[least] = 1;
        const Vec3 e1 = normalize(cross(u, helper));
        const Vec3 e2 = cross(u, e1);

        const Origin origin{line, "c"};
        Mesh& mesh = running_mesh(origin);
        const auto first = static_cast<std::uint32_t>(mesh.positions.size());
        const auto first_normal = static_cast<std::uint32_t>(mesh.normals.size());
        // A ring of vertices at one end; where the radius is 0 they all sit on the axis, and
        // take the normals of the middles of the segments (each serves one triangle).
        auto ring = [&](const Vec3& centre, double radius) {
            const double half = radius == 0 ? 0.5 : 0;
            for (int i = 0; i < kConeSegments; ++i) {
                double s, c;
                detail::portable_sincos_degrees(360.0 * (i + half) / kConeSegments, s, c);
                const Vec3 radial = c * e1 + s * e2;
                mesh.positions.push_back(centre + radius * radial);
                mesh.normals.push_back(height * radial + (rb - ra) * u);
            }
        };
        ring(base, rb);
        ring(apex, ra);
        const std::uint32_t n = kConeSegments;
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t j = (i + 1) % n;
            const std::uint32_t b0 = i, b1 = j, a0 = n + i, a1 = n + j;
            if (rb > 0) add_triangle(mesh, first, first_normal, {b0, b1, ra > 0 ? a1 : a0});
            if (ra > 0) add_triangle(mesh, first, first_normal, {b0, a1, a0});
        }
    }

    static void add_triangle(Mesh& mesh, std::uint32_t first, std::uint32_t first_normal,
                             Index3 t) {
        mesh.triangles.push_back({first + t[0], first + t[1], first + t[2]});
        mesh.normal_indices.push_back(
            {first_normal + t[0], first_normal + t[1], first_normal + t[2]});
    }

    // ---- building the scene

    MaterialRef material_ref() const {
        if (current_material_.empty()) return std::monostate{};
        return current_material_;
    }

    template <class T>
    void add_object(T object, Origin origin) {
        scene_.objects.emplace_back(std::move(object));
        object_origins_.push_back(origin);
        mesh_open_ = false;
    }

    // The mesh that triangles of the current material join: the last object while it is a
    // mesh of that material, else a new one. A teapot of 10,000 patches is then one object.
    Mesh& running_mesh(Origin origin) {
        if (!mesh_open_ || mesh_material_ != current_material_) {
            Mesh mesh;
            mesh.material = material_ref();
            add_object(std::move(mesh), origin);
            mesh_open_ = true;
            mesh_material_ = current_material_;
        }
        return std::get<Mesh>(scene_.objects.back());
    }

    void finish() {
        // Lights without a colour share a total of sqrt(n) among the n lights of the file.
        for (const std::size_t i : uncoloured_) {
            std::get<PointLight>(scene_.lights[i]).intensity =
                1 / std::sqrt(static_cast<double>(scene_.lights.size()));
        }
        for (Object& object : scene_.objects) {
            if (auto* mesh = std::get_if<Mesh>(&object); mesh && mesh->normals.empty()) {
                mesh->normal_indices.clear();  // all flat: nothing to index
            }
        }
    }

    // validate()'s error, which names a JSON Pointer into the Scene, restated at the NFF line
    // that produced the value.
    SceneError located(const SceneError& e) const {
        const std::vector<std::string_view> t = pointer_tokens(e.path);
        std::string_view sentence = e.message;
        if (sentence.starts_with(e.path + ": ")) sentence.remove_prefix(e.path.size() + 2);
        Origin origin;
        std::string subject;  // the value within the entity, when there are several
        std::string what(sentence);
        const std::string_view head = t.empty() ? "" : t[0];
        const std::string_view key = t.size() > 1 ? t[1] : "";
        if (head == "image") {
            origin = resolution_;
            subject = key;  // width, height
        } else if (head == "camera") {
            if (key == "position") origin = from_;
            if (key == "up") origin = up_;
            if (key == "look_at") {
                origin = at_;
                if (const std::size_t p = what.find("position"); p != std::string::npos) {
                    what.replace(p, 8, "the eye ('from')");
                }
            }
            if (key == "fov") {
                origin = angle_;
                what = "gives a vertical field of view of " + std::to_string(scene_.camera.fov) +
                       " degrees over " + std::to_string(scene_.image.height) +
                       " rows, which must be greater than 0 and less than 180";
            }
        } else if (head == "render" && key == "background") {
            origin = background_;
            if (t.size() > 2) subject = component(t[2], true);
        } else if (head == "materials") {
            if (const auto it = material_lines_.find(std::string(key)); it != material_lines_.end())
                origin = {it->second, "f"};
            if (t.size() > 2) subject = material_field(t[2]);
            if (t.size() > 3) subject = component(t[3], true);
        } else if (head == "lights" && to_index(key) < light_origins_.size()) {
            origin = light_origins_[to_index(key)];
            if (t.size() > 2) subject = t[2] == "intensity" ? "intensity" : "";
            if (t.size() > 3) subject = component(t[3], t[2] == "color");
        } else if (head == "objects" && to_index(key) < object_origins_.size()) {
            origin = object_origins_[to_index(key)];
            for (std::size_t i = 2; i < t.size(); ++i) {
                if (!subject.empty()) subject += ' ';
                subject += t[i];
            }
        }
        if (origin.line == 0) return e;  // not from the file (cannot happen): as it is
        SceneError located = nff_error(ErrorCode::invalid_scene, origin.line, origin.entity,
                                       subject.empty() ? what : subject + " " + what);
        return located;
    }

    Tokens tokens_;
    int last_line_ = 0;                      // of the last word taken
    std::array<std::string_view, 8> words_;  // of the group being read, and their lines
    std::array<int, 8> word_lines_{};
    Scene scene_;
    std::vector<Vec3> vertices_, normals_;  // of the polygon being read, reused
    std::vector<std::uint32_t> normal_index_;
    std::map<MaterialKey, std::string> material_names_;
    std::map<std::string, int> material_lines_;
    std::string current_material_;  // empty: the default material
    bool mesh_open_ = false;        // the last object is a mesh that triangles may join
    std::string mesh_material_;
    std::vector<std::size_t> uncoloured_;  // lights whose intensity depends on the count
    int view_line_ = 0;
    Origin from_, at_, up_, angle_, resolution_, background_;
    std::vector<Origin> light_origins_, object_origins_;
};

bool ends_with_nff(std::string_view name) {
    constexpr std::string_view kExtension = ".nff";
    if (name.size() < kExtension.size()) return false;
    const std::string_view tail = name.substr(name.size() - kExtension.size());
    return std::equal(tail.begin(), tail.end(), kExtension.begin(), [](char a, char b) {
        return std::tolower(static_cast<unsigned char>(a)) == b;
    });
}

}  // namespace

bool looks_like_nff(std::string_view text) {
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
    std::size_t start = 0;
    while (start < text.size() && is_space(text[start]))
        ++start;
    if (start == text.size() || text[start] == '{') return false;
    if (text[start] == '#') return true;
    std::size_t end = start;
    while (end < text.size() && !is_space(text[end]) && text[end] != '#')
        ++end;
    return index_in(text.substr(start, end - start), kEntities) >= 0;
}

Expected<ValidScene, SceneError> parse_valid_nff(std::string_view text) {
    try {
        return Reader(text).read();
    } catch (Refusal& r) {
        return Unexpected{std::move(r.error)};
    }
}

Expected<ValidScene, SceneError> parse_valid_scene_text(std::string_view text,
                                                        std::string_view name, int threads,
                                                        const SceneFiles& files) {
    if (ends_with_nff(name) || looks_like_nff(text)) return parse_valid_nff(text);
    return parse_valid_scene(text, threads, files);
}

namespace {

Expected<Scene, SceneError> released(Expected<ValidScene, SceneError> scene) {
    if (!scene) return Unexpected{scene.error()};
    return std::move(scene).value().release();
}

}  // namespace

Expected<Scene, SceneError> parse_nff(std::string_view text) {
    return released(parse_valid_nff(text));
}

Expected<Scene, SceneError> parse_scene_text(std::string_view text, std::string_view name,
                                             int threads, const SceneFiles& files) {
    return released(parse_valid_scene_text(text, name, threads, files));
}

Scene spd_procedure(Scene scene) {
    const int rows = scene.image.height;
    if (scene.image.width < 1 || rows < 1 || scene.image.width == INT_MAX || rows == INT_MAX) {
        throw std::invalid_argument("spd_procedure: the image must be 1 to INT_MAX - 1 pixels");
    }
    // Half a pixel more on each side: the new pixel centres fall on the old pixel corners.
    scene.camera.fov = 2 * atan_degrees(tan_degrees(scene.camera.fov / 2) * (rows + 1.0) / rows);
    scene.image.width += 1;
    scene.image.height += 1;
    // The SPD's "maximum depth 5" counts the eye ray as the first level: five levels of rays
    // are our max_depth 4 (eye ray at depth 0). The published counts agree to within 0.1%.
    scene.render.max_depth = 4;
    scene.render.min_weight = 0;
    // Its rule 8: a ray that hits a transparent surface spawns a reflected ray as well.
    scene.render.spd_rays = true;
    scene.render.samples = 1;
    scene.render.adaptive.reset();
    return scene;
}

}  // namespace tessera
