// Reading JSON text into typed values, with every error naming its place: line and column while
// the text is not JSON, a JSON Pointer (RFC 6901) once it is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/long_strings.h"
#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/scene.h"
#include "tessera/vec3.h"

namespace tessera::detail {

using Json = nlohmann::json;

// Deeper nesting than any scene needs; the limit keeps hostile input from costing much.
inline constexpr int kMaxJsonDepth = 64;

// Parses JSON text, refusing what nlohmann's own parser lets through: a duplicate key (it keeps
// the last one silently), nesting deeper than kMaxJsonDepth, and numbers beyond a double's range.
// String literals of at least `long_string_bytes` are decoded here, much faster than nlohmann
// does (scene/long_strings.h); the document and any error are the same as parse_json_plain()'s.
Expected<Json, SceneError> parse_json(std::string_view text,
                                      std::size_t long_string_bytes = kLongStringBytes);
// The same with every literal left to nlohmann: the reference that parse_json() must equal.
Expected<Json, SceneError> parse_json_plain(std::string_view text);

// `pointer` extended by one reference token: a key, with `~` and `/` escaped, or an index.
std::string pointer_append(std::string_view pointer, std::string_view key);
std::string pointer_append(std::string_view pointer, std::size_t index);

// The error for the value at `pointer`: "<pointer>: <sentence>".
SceneError scene_error(std::string pointer, std::string_view sentence);

// `text` as a JSON string literal, for quoting a user's value in a message.
std::string json_string(std::string_view text);

// Thrown while reading a parsed document; parse_scene() catches it and returns the error.
class JsonError : public std::runtime_error {
  public:
    explicit JsonError(SceneError e) : std::runtime_error(e.message), error_(std::move(e)) {}
    const SceneError& error() const { return error_; }

  private:
    SceneError error_;
};

// A JSON value and its pointer. Typed reads throw JsonError naming the value; the cursor
// refers to the document, which must outlive it.
class JsonCursor {
  public:
    explicit JsonCursor(const Json& value, std::string pointer = "")
        : value_(&value), pointer_(std::move(pointer)) {}

    const Json& json() const { return *value_; }
    const std::string& pointer() const { return pointer_; }

    SceneError error(std::string_view sentence) const { return scene_error(pointer_, sentence); }
    [[noreturn]] void fail(std::string_view sentence) const;

    // Objects. expect_keys() checks that this is an object whose keys are all in `known`
    // (suggesting a known key for a likely typo).
    void expect_keys(std::span<const std::string_view> known) const;
    void expect_keys(std::initializer_list<std::string_view> known) const {
        expect_keys(std::span(known.begin(), known.size()));
    }
    bool has(std::string_view key) const;
    std::optional<JsonCursor> find(std::string_view key) const;
    JsonCursor at(std::string_view key) const;  // fails with "is required" when absent
    const Json::object_t& object() const;

    // Arrays.
    std::size_t array_size() const;
    JsonCursor operator[](std::size_t index) const;

    // Scalars. integer() takes integer-valued floats (640.0) too.
    double number() const;
    int integer() const;
    std::uint64_t uint64() const;
    const std::string& string() const;
    // Index into `names` of this string; "unknown <what> "x" (expected a, b or c)" otherwise.
    std::size_t choice(std::span<const std::string_view> names, std::string_view what) const;

    // Vectors. The array readers build no cursor per element, so that a mesh of millions of
    // triangles reads at the speed of the DOM.
    Vec3 vec3() const;
    std::vector<Vec3> vec3_array() const;
    std::vector<Index3> index3_array() const;  // non-negative integers below 2^32

    // Reads the member `key` into `out` when present, keeping the default otherwise.
    void optional(std::string_view key, double& out) const;
    void optional(std::string_view key, int& out) const;
    void optional(std::string_view key, std::uint64_t& out) const;
    void optional(std::string_view key, Vec3& out) const;

  private:
    const Json* value_;
    std::string pointer_;
};

}  // namespace tessera::detail
