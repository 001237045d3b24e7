#include "warnings_answer.h"

namespace tessera::server {

namespace {

// Room kept at the header's end for " (and 18446744073709551615 more)".
constexpr std::size_t kMoreRoom = 32;

std::string plural(std::size_t n) {
    return std::to_string(n) + (n == 1 ? " warning" : " warnings");
}

std::string percent_encoded(std::string_view text) {
    static constexpr char kHex[] = "0123456789ABCDEF";
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (byte < 0x20 || byte > 0x7e || c == '%' || c == '|') {
            out += '%';
            out += kHex[byte >> 4];
            out += kHex[byte & 15];
        } else {
            out += c;
        }
    }
    return out;
}

// The first `size` bytes of percent-encoded text, without splitting an escape, and "...".
std::string cut_encoded(const std::string& text, std::size_t size) {
    std::size_t end = size > 3 ? size - 3 : 0;
    if (end >= text.size()) return text;
    if (end >= 1 && text[end - 1] == '%') {
        end -= 1;
    } else if (end >= 2 && text[end - 2] == '%') {
        end -= 2;
    }
    return text.substr(0, end) + "...";
}

// The first `size` bytes of a message, not splitting a UTF-8 sequence, and "...".
std::string cut_message(const std::string& text, std::size_t size) {
    if (text.size() <= size) return text;
    std::size_t end = size - 3;
    while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xc0) == 0x80)
        --end;
    return text.substr(0, end) + "...";
}

}  // namespace

std::string warnings_header(const std::vector<SceneWarning>& warnings) {
    if (warnings.empty()) return {};
    std::string out = plural(warnings.size()) + ": ";
    const std::size_t room = kMaxWarningsHeaderBytes - kMoreRoom;
    std::size_t shown = 0;
    for (const SceneWarning& w : warnings) {
        std::string item = percent_encoded(w.path.empty() ? w.message : w.path + ": " + w.message);
        const std::size_t separator = shown == 0 ? 0 : 3;
        if (out.size() + separator + item.size() > room) {
            // The first one always shows, cut to fit; later ones are counted.
            if (shown == 0) {
                out += cut_encoded(item, room - out.size());
                ++shown;
            }
            break;
        }
        if (shown > 0) out += " | ";
        out += item;
        ++shown;
    }
    if (shown < warnings.size())
        out += " (and " + std::to_string(warnings.size() - shown) + " more)";
    return out;
}

nlohmann::json warnings_json(const std::vector<SceneWarning>& warnings) {
    nlohmann::json list = nlohmann::json::array();
    std::size_t bytes = 0;
    for (std::size_t i = 0; i < warnings.size() && i < kMaxWarningsListed; ++i) {
        nlohmann::json item = {{"path", cut_message(warnings[i].path, kMaxWarningBytes)},
                               {"message", cut_message(warnings[i].message, kMaxWarningBytes)}};
        // As the answer writes it (escapes included, bad UTF-8 replaced).
        bytes += item.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).size() + 1;
        if (i > 0 && bytes > kMaxWarningsJsonBytes) break;
        list.push_back(std::move(item));
    }
    return list;
}

void add_warnings(nlohmann::json& answer, const std::vector<SceneWarning>& warnings) {
    nlohmann::json list = warnings_json(warnings);
    const std::size_t listed = list.size();
    answer["warnings"] = std::move(list);
    if (listed < warnings.size()) answer["warnings_more"] = warnings.size() - listed;
}

}  // namespace tessera::server
