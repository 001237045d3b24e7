#include "scene/long_strings.h"

#include <cstdint>
#include <cstring>

#include "scene/huge_pages.h"

namespace tessera::detail {
namespace {

constexpr std::uint64_t kOnes = 0x0101010101010101ull;
constexpr std::uint64_t kHighs = 0x8080808080808080ull;

// Whether any of the 8 bytes of `w` needs a closer look: a control character, a byte from
// 0x80, a backslash or a quote (the classic bit tricks for a byte below n or equal to c).
bool special(std::uint64_t w) {
    const std::uint64_t below_space = (w - 0x20 * kOnes) & ~w;
    const std::uint64_t backslash = ((w ^ (0x5c * kOnes)) - kOnes) & ~(w ^ (0x5c * kOnes));
    const std::uint64_t quote = ((w ^ (0x22 * kOnes)) - kOnes) & ~(w ^ (0x22 * kOnes));
    return ((below_space | backslash | quote | w) & kHighs) != 0;
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// The 4 hex digits after a `\u` at raw[i] (the backslash), or -1.
long code_unit(std::string_view raw, std::size_t i) {
    if (i + 6 > raw.size() || raw[i] != '\\' || raw[i + 1] != 'u') return -1;
    long unit = 0;
    for (std::size_t k = i + 2; k < i + 6; ++k) {
        const int d = hex_digit(raw[k]);
        if (d < 0) return -1;
        unit = unit * 16 + d;
    }
    return unit;
}

// Writes `cp` as UTF-8 at `to` (no more bytes than its \u escape took), returning the end.
char* append_utf8(char* to, std::uint32_t cp) {
    const auto byte = [&](std::uint32_t b) { *to++ = static_cast<char>(b); };
    if (cp < 0x80) {
        byte(cp);
    } else if (cp < 0x800) {
        byte(0xc0 | (cp >> 6));
        byte(0x80 | (cp & 0x3f));
    } else if (cp < 0x10000) {
        byte(0xe0 | (cp >> 12));
        byte(0x80 | ((cp >> 6) & 0x3f));
        byte(0x80 | (cp & 0x3f));
    } else {
        byte(0xf0 | (cp >> 18));
        byte(0x80 | ((cp >> 12) & 0x3f));
        byte(0x80 | ((cp >> 6) & 0x3f));
        byte(0x80 | (cp & 0x3f));
    }
    return to;
}

// Offset of the quote that closes the literal whose contents start at `begin`, or npos: the
// first quote after `begin` not escaped by an odd run of backslashes.
std::size_t closing_quote(std::string_view json, std::size_t begin) {
    std::size_t at = begin;
    while (true) {
        const void* q = std::memchr(json.data() + at, '"', json.size() - at);
        if (q == nullptr) return std::string_view::npos;
        const auto quote = static_cast<std::size_t>(static_cast<const char*>(q) - json.data());
        std::size_t backslashes = 0;
        while (quote - backslashes > begin && json[quote - backslashes - 1] == '\\')
            ++backslashes;
        if (backslashes % 2 == 0) return quote;
        at = quote + 1;
    }
}

}  // namespace

bool decode_json_string(std::string_view raw, std::string& out) {
    // Decoded, the text is at most as long as raw; 8 bytes to spare let every plain word of
    // the raw text be stored whole.
    const std::size_t start = out.size();
    resize_huge(out, start + raw.size() + 8);
    char* const first = out.data() + start;
    char* to = first;
    const char* at = raw.data();
    const char* const end = at + raw.size();
    const auto put = [&](char c) { *to++ = c; };
    while (at != end) {
        if (end - at >= 8) {
            std::uint64_t w;
            std::memcpy(&w, at, 8);
            if (!special(w)) {
                std::memcpy(to, &w, 8);
                to += 8;
                at += 8;
                continue;
            }
        }
        const auto c = static_cast<unsigned char>(*at);
        if (c >= 0x20 && c < 0x80 && c != '\\' && c != '"') {
            put(*at++);
            continue;
        }
        if (c != '\\' || end - at < 2) return false;
        switch (at[1]) {
            case '"':
                put('"');
                break;
            case '\\':
                put('\\');
                break;
            case '/':
                put('/');
                break;
            case 'b':
                put('\b');
                break;
            case 'f':
                put('\f');
                break;
            case 'n':
                put('\n');
                break;
            case 'r':
                put('\r');
                break;
            case 't':
                put('\t');
                break;
            case 'u': {
                const std::string_view rest(at, static_cast<std::size_t>(end - at));
                const long unit = code_unit(rest, 0);
                if (unit < 0 || (unit >= 0xdc00 && unit <= 0xdfff)) return false;
                std::uint32_t code_point = static_cast<std::uint32_t>(unit);
                at += 6;
                if (unit >= 0xd800 && unit <= 0xdbff) {
                    const long low = code_unit(rest, 6);
                    if (low < 0xdc00 || low > 0xdfff) return false;
                    code_point = 0x10000 + ((code_point - 0xd800) << 10) +
                                 (static_cast<std::uint32_t>(low) - 0xdc00);
                    at += 6;
                }
                to = append_utf8(to, code_point);
                continue;
            }
            default:
                return false;
        }
        at += 2;
    }
    out.resize(start + static_cast<std::size_t>(to - first));
    return true;
}

std::optional<LongStrings> take_long_strings(std::string_view json, std::size_t min_bytes) {
    LongStrings taken;
    std::size_t copied = 0;  // json[0, copied) is in taken.text
    std::size_t ordinal = 0;
    std::size_t at = 0;
    while (at < json.size()) {
        // Outside a literal, a quote can only open one (in valid JSON).
        const void* q = std::memchr(json.data() + at, '"', json.size() - at);
        if (q == nullptr) break;
        const auto open = static_cast<std::size_t>(static_cast<const char*>(q) - json.data());
        const std::size_t close = closing_quote(json, open + 1);
        if (close == std::string_view::npos) break;  // unterminated: nlohmann names it
        const std::string_view raw = json.substr(open + 1, close - open - 1);
        if (raw.size() >= min_bytes) {
            LongStrings::Literal literal{ordinal, {}};
            if (decode_json_string(raw, literal.value)) {
                if (taken.literals.empty()) taken.text.reserve(json.size() - raw.size());
                taken.text.append(json.substr(copied, open + 1 - copied));
                copied = close;  // the closing quote stays
                taken.literals.push_back(std::move(literal));
            }
        }
        ++ordinal;
        at = close + 1;
    }
    if (taken.literals.empty()) return std::nullopt;
    taken.text.append(json.substr(copied));
    return taken;
}

}  // namespace tessera::detail
