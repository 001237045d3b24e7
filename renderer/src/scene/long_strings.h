// Long string literals taken out of JSON text before nlohmann reads it: its lexer appends a
// string one character at a time, which makes a mesh's 37 MB of OBJ text most of the parse.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::detail {

// Literals shorter than this are left to nlohmann: taking them out would save little.
inline constexpr std::size_t kLongStringBytes = 64 * 1024;

struct LongStrings {
    // The JSON text with each long literal replaced by "": the same tokens in the same order.
    std::string text;
    struct Literal {
        std::size_t ordinal;  // among all string literals of the text (keys too), from 0
        std::string value;    // unescaped
    };
    std::vector<Literal> literals;  // in the order of the text
};

// The literals of `json` of at least `min_bytes` between their quotes that decode_json_string()
// can decode, taken out; nothing when there is none. Invalid JSON may give any result here:
// the parse of the remaining text fails wherever the whole text's parse would.
std::optional<LongStrings> take_long_strings(std::string_view json,
                                             std::size_t min_bytes = kLongStringBytes);

// Appends the value of the string literal whose text between the quotes is `raw`, decoded as
// JSON decodes it (every escape, \u surrogate pairs to UTF-8). False, with `out` in any state,
// for anything else (a raw control character, a bad escape, any byte from 0x80, which would
// need UTF-8 validation): that literal is left to nlohmann, which names the problem.
bool decode_json_string(std::string_view raw, std::string& out);

}  // namespace tessera::detail
