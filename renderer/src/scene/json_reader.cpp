#include "scene/json_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace tessera::detail {
namespace {

// 1-based line and column of the byte at `offset`; an offset at the end of the text names the
// place just past its last character.
void line_column(std::string_view text, std::size_t offset, int& line, int& column) {
    offset = std::min(offset, text.size());
    const std::string_view before = text.substr(0, offset);
    line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
    const std::size_t newline = before.rfind('\n');
    const std::size_t line_start = newline == std::string_view::npos ? 0 : newline + 1;
    column = 1 + static_cast<int>(offset - line_start);
}

// Byte offset of the bracket that opens nesting level `level`. Only called on a prefix that
// the parser accepted, so brackets inside strings are the only ones to skip.
std::size_t offset_of_level(std::string_view text, int level) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char ch = text[i];
        if (in_string) {
            if (escaped) {
                escaped = false;
            } else if (ch == '\\') {
                escaped = true;
            } else if (ch == '"') {
                in_string = false;
            }
        } else if (ch == '"') {
            in_string = true;
        } else if (ch == '[' || ch == '{') {
            if (++depth == level) return i;
        } else if (ch == ']' || ch == '}') {
            --depth;
        }
    }
    return text.size();
}

// nlohmann's description without its "[json.exception...] parse error at line L, column C: "
// prefix, since the place is computed here from the byte offset.
std::string description(const Json::exception& ex) {
    std::string_view what = ex.what();
    if (const std::size_t at = what.find(", column "); at != std::string_view::npos) {
        if (const std::size_t colon = what.find(": ", at); colon != std::string_view::npos) {
            return std::string(what.substr(colon + 2));
        }
    }
    if (const std::size_t bracket = what.find("] "); bracket != std::string_view::npos) {
        return std::string(what.substr(bracket + 2));
    }
    return std::string(what);
}

SceneError malformed(std::string_view text, std::size_t offset, std::string_view description) {
    SceneError e;
    e.code = ErrorCode::malformed_json;
    line_column(text, offset, e.line, e.column);
    e.message = "line " + std::to_string(e.line) + ", column " + std::to_string(e.column) + ": " +
                std::string(description);
    return e;
}

// Builds the DOM as nlohmann's own SAX DOM parser does, but keeps every value a user sent: a
// repeated key is an error instead of a silent overwrite.
class DomBuilder {
  public:
    using number_integer_t = Json::number_integer_t;
    using number_unsigned_t = Json::number_unsigned_t;
    using number_float_t = Json::number_float_t;
    using string_t = Json::string_t;
    using binary_t = Json::binary_t;

    // `taken`: the long literals taken out of `text`, put back as their turn comes.
    DomBuilder(std::string_view text, LongStrings* taken) : text_(text), taken_(taken) {}

    Json& root() { return root_; }
    const std::optional<SceneError>& error() const { return error_; }

    bool null() { return scalar(nullptr); }
    bool boolean(bool value) { return scalar(value); }
    bool number_integer(number_integer_t value) { return scalar(value); }
    bool number_unsigned(number_unsigned_t value) { return scalar(value); }
    bool number_float(number_float_t value, const string_t&) {
        if (!std::isfinite(value)) return refuse_number();
        return scalar(value);
    }
    bool string(string_t& value) {
        put_back(value);
        return scalar(std::move(value));
    }
    bool binary(binary_t&) { return false; }  // JSON text has no binary values

    bool start_object(std::size_t) { return open(Json::object()); }
    bool start_array(std::size_t) { return open(Json::array()); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }

    bool key(string_t& key) {
        put_back(key);
        Frame& frame = frames_.back();
        if (frame.container->contains(key)) {
            error_ = scene_error(pointer_append(pointer(false), key), "duplicate key");
            return false;
        }
        frame.key = std::move(key);
        return true;
    }

    bool parse_error(std::size_t position, const std::string&, const Json::exception& ex) {
        if (dynamic_cast<const Json::out_of_range*>(&ex) != nullptr) return refuse_number();
        // `position` counts the characters read, the offending one included.
        error_ = malformed(text_, position == 0 ? 0 : position - 1, description(ex));
        return false;
    }

  private:
    struct Frame {
        Json* container;
        std::string key;  // in an object, the key of the value being read
    };

    // Pointer of the value being read; with `include_open` false, of the innermost container.
    std::string pointer(bool include_open = true) const {
        std::string p;
        const std::size_t n = include_open ? frames_.size() : frames_.size() - 1;
        for (std::size_t i = 0; i < n; ++i) {
            const Json& c = *frames_[i].container;
            if (c.is_object()) {
                p = pointer_append(p, frames_[i].key);
            } else {
                // Below the innermost frame, the open child is the array's last element.
                p = pointer_append(p, i + 1 == frames_.size() ? c.size() : c.size() - 1);
            }
        }
        return p;
    }

    // Keys and string values together are the text's string literals, met in its order.
    void put_back(string_t& literal) {
        if (taken_ != nullptr && next_taken_ < taken_->literals.size() &&
            taken_->literals[next_taken_].ordinal == literals_) {
            literal = std::move(taken_->literals[next_taken_++].value);
        }
        ++literals_;
    }

    bool refuse_number() {
        error_ = scene_error(pointer(), "must be a finite number");
        return false;
    }

    bool scalar(Json value) {
        insert(std::move(value));
        return true;
    }

    Json* insert(Json value) {
        if (frames_.empty()) {
            root_ = std::move(value);
            return &root_;
        }
        Frame& frame = frames_.back();
        if (frame.container->is_array()) {
            auto& array = *frame.container->get_ptr<Json::array_t*>();
            array.push_back(std::move(value));
            return &array.back();
        }
        auto& object = *frame.container->get_ptr<Json::object_t*>();
        return &object.emplace(frame.key, std::move(value)).first->second;
    }

    bool open(Json container) {
        if (frames_.size() == kMaxJsonDepth) {
            error_ = malformed(text_, offset_of_level(text_, kMaxJsonDepth + 1),
                               "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels");
            error_->path = pointer();
            return false;
        }
        // Pointers into a parent stay valid: a container grows only while it is innermost.
        frames_.push_back({insert(std::move(container)), {}});
        return true;
    }

    bool close() {
        frames_.pop_back();
        return true;
    }

    std::string_view text_;
    LongStrings* taken_;
    std::size_t next_taken_ = 0;
    std::size_t literals_ = 0;
    Json root_;
    std::vector<Frame> frames_;
    std::optional<SceneError> error_;
};

template <class T>
bool fits(double d) {
    return d >= static_cast<double>(std::numeric_limits<T>::min()) &&
           // max + 1 is exact for int and uint32; for uint64 the max itself rounds up to 2^64.
           d < static_cast<double>(std::numeric_limits<T>::max()) + 1.0;
}

// The value of an integer-valued JSON number (an integer, or a float such as 640.0) when it fits
// T; `integral` says whether it was an integer at all.
template <class T>
std::optional<T> integer_value(const Json& j, bool& integral) {
    integral = true;
    if (j.is_number_unsigned()) {
        const auto v = j.get<std::uint64_t>();
        if (std::in_range<T>(v)) return static_cast<T>(v);
        return std::nullopt;
    }
    if (j.is_number_integer()) {
        const auto v = j.get<std::int64_t>();
        if (std::in_range<T>(v)) return static_cast<T>(v);
        return std::nullopt;
    }
    if (j.is_number_float()) {
        const double d = j.get<double>();
        if (std::isfinite(d) && std::floor(d) == d) {
            if (fits<T>(d)) return static_cast<T>(d);
            return std::nullopt;
        }
    }
    integral = false;
    return std::nullopt;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// A known key that `key` is probably a typo of: within two edits, and not a total rewrite.
std::optional<std::string_view> suggestion(std::string_view key,
                                           std::span<const std::string_view> known) {
    std::optional<std::string_view> best;
    std::size_t best_distance = 3;
    for (std::string_view k : known) {
        const std::size_t d = edit_distance(key, k);
        if (d < best_distance && d < key.size()) {
            best = k;
            best_distance = d;
        }
    }
    return best;
}

std::string one_of(std::span<const std::string_view> names) {
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) list += i + 1 == names.size() ? " or " : ", ";
        list += names[i];
    }
    return list;
}

// parse_json() on the text as it is, or with the long literals `taken` out of it.
Expected<Json, SceneError> parse_dom(std::string_view text, LongStrings* taken) {
    DomBuilder builder(text, taken);
    const bool ok = Json::sax_parse(text.data(), text.data() + text.size(), &builder);
    // JSON has no place for a NUL byte, not even in a string (control characters are escaped
    // there), and nlohmann's lexer takes one for the end of the input: what follows it would
    // be dropped without a word. It is the problem to name unless the parser met one first.
    if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
        const SceneError at_nul = malformed(text, nul, "a NUL byte, which JSON does not allow");
        const SceneError* before = !ok && builder.error() ? &*builder.error() : nullptr;
        const bool earlier =
            before && (before->line == 0 || before->line < at_nul.line ||
                       (before->line == at_nul.line && before->column < at_nul.column));
        return Unexpected{earlier ? *before : at_nul};
    }
    if (!ok) {
        if (builder.error()) return Unexpected{*builder.error()};
        // Every path that stops the parser records why; this is a safety net.
        SceneError e;
        e.code = ErrorCode::malformed_json;
        e.message = "not valid JSON";
        return Unexpected{e};
    }
    return std::move(builder.root());
}

}  // namespace

Expected<Json, SceneError> parse_json(std::string_view text, std::size_t long_string_bytes) {
    // The document is the same either way; only a failure needs the whole text, to name the
    // place of the problem in it.
    if (auto taken = take_long_strings(text, long_string_bytes)) {
        if (auto document = parse_dom(taken->text, &*taken)) return document;
    }
    return parse_dom(text, nullptr);
}

Expected<Json, SceneError> parse_json_plain(std::string_view text) {
    return parse_dom(text, nullptr);
}

std::string pointer_append(std::string_view pointer, std::string_view key) {
    std::string p;
    p.reserve(pointer.size() + key.size() + 1);
    p += pointer;
    p += '/';
    for (char ch : key) {
        if (ch == '~') {
            p += "~0";
        } else if (ch == '/') {
            p += "~1";
        } else {
            p += ch;
        }
    }
    return p;
}

std::string pointer_append(std::string_view pointer, std::size_t index) {
    std::string p(pointer);
    p += '/';
    p += std::to_string(index);
    return p;
}

SceneError scene_error(std::string pointer, std::string_view sentence) {
    SceneError e;
    e.code = ErrorCode::invalid_scene;
    // The whole document has the empty pointer, which would make a message start with ": ".
    e.message = pointer.empty() ? "the scene " + std::string(sentence)
                                : pointer + ": " + std::string(sentence);
    e.path = std::move(pointer);
    return e;
}

std::string json_string(std::string_view text) {
    return Json(std::string(text)).dump(-1, ' ', false, Json::error_handler_t::replace);
}

void JsonCursor::fail(std::string_view sentence) const {
    throw JsonError(error(sentence));
}

void JsonCursor::expect_keys(std::span<const std::string_view> known) const {
    for (const auto& [key, value] : object()) {
        if (std::find(known.begin(), known.end(), key) != known.end()) continue;
        std::string sentence = "unknown key";
        if (auto k = suggestion(key, known)) {
            sentence += " (did you mean \"" + std::string(*k) + "\"?)";
        }
        throw JsonError(scene_error(pointer_append(pointer_, key), sentence));
    }
}

bool JsonCursor::has(std::string_view key) const {
    return object().contains(key);
}

std::optional<JsonCursor> JsonCursor::find(std::string_view key) const {
    const auto& o = object();
    const auto it = o.find(key);
    if (it == o.end()) return std::nullopt;
    return JsonCursor(it->second, pointer_append(pointer_, key));
}

JsonCursor JsonCursor::at(std::string_view key) const {
    if (auto member = find(key)) return *std::move(member);
    throw JsonError(scene_error(pointer_append(pointer_, key), "is required"));
}

const Json::object_t& JsonCursor::object() const {
    if (!value_->is_object()) fail("must be an object");
    return *value_->get_ptr<const Json::object_t*>();
}

std::size_t JsonCursor::array_size() const {
    if (!value_->is_array()) fail("must be an array");
    return value_->size();
}

JsonCursor JsonCursor::operator[](std::size_t index) const {
    return JsonCursor((*value_)[index], pointer_append(pointer_, index));
}

double JsonCursor::number() const {
    if (!value_->is_number()) fail("must be a number");
    const double d = value_->get<double>();
    if (!std::isfinite(d)) fail("must be a finite number");
    return d;
}

int JsonCursor::integer() const {
    bool integral;
    if (auto v = integer_value<int>(*value_, integral)) return *v;
    if (!integral) fail("must be an integer");
    fail("must be an integer from " + std::to_string(std::numeric_limits<int>::min()) + " to " +
         std::to_string(std::numeric_limits<int>::max()));
}

std::uint64_t JsonCursor::uint64() const {
    bool integral;
    if (auto v = integer_value<std::uint64_t>(*value_, integral)) return *v;
    if (!integral || value_->get<double>() < 0) fail("must be a non-negative integer");
    fail("must be at most " + std::to_string(std::numeric_limits<std::uint64_t>::max()));
}

const std::string& JsonCursor::string() const {
    if (!value_->is_string()) fail("must be a string");
    return *value_->get_ptr<const std::string*>();
}

std::size_t JsonCursor::choice(std::span<const std::string_view> names,
                               std::string_view what) const {
    const std::string& s = string();
    const auto it = std::find(names.begin(), names.end(), s);
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
    fail("unknown " + std::string(what) + " " + json_string(s) + " (expected " + one_of(names) +
         ")");
}

Vec3 JsonCursor::vec3() const {
    if (!value_->is_array() || value_->size() != 3) fail("must be an array of 3 numbers");
    Vec3 v;
    for (int k = 0; k < 3; ++k)
        v[k] = (*this)[static_cast<std::size_t>(k)].number();
    return v;
}

std::vector<Vec3> JsonCursor::vec3_array() const {
    const std::size_t n = array_size();
    std::vector<Vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Json& e = (*value_)[i];
        bool ok = e.is_array() && e.size() == 3;
        for (std::size_t k = 0; ok && k < 3; ++k) {
            ok = e[k].is_number();
            if (ok) out[i][static_cast<int>(k)] = e[k].get<double>();
        }
        // The slow path names the element, and the component when only that is wrong.
        if (!ok || !is_finite(out[i])) out[i] = (*this)[i].vec3();
    }
    return out;
}

std::vector<Index3> JsonCursor::index3_array() const {
    const std::size_t n = array_size();
    std::vector<Index3> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Json& e = (*value_)[i];
        if (!e.is_array() || e.size() != 3) (*this)[i].fail("must be an array of 3 indices");
        for (std::size_t k = 0; k < 3; ++k) {
            const Json& index = e[k];
            bool integral;
            if (auto v = integer_value<std::uint32_t>(index, integral)) {
                out[i][k] = *v;
                continue;
            }
            const JsonCursor c((*value_)[i][k], pointer_append(pointer_append(pointer_, i), k));
            if (!integral || index.get<double>() < 0) c.fail("must be a non-negative integer");
            c.fail("must be less than 4294967296");
        }
    }
    return out;
}

void JsonCursor::optional(std::string_view key, double& out) const {
    if (auto c = find(key)) out = c->number();
}

void JsonCursor::optional(std::string_view key, int& out) const {
    if (auto c = find(key)) out = c->integer();
}

void JsonCursor::optional(std::string_view key, std::uint64_t& out) const {
    if (auto c = find(key)) out = c->uint64();
}

void JsonCursor::optional(std::string_view key, Vec3& out) const {
    if (auto c = find(key)) out = c->vec3();
}

}  // namespace tessera::detail
