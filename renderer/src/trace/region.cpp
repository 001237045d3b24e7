#include "tessera/region.h"

#include <algorithm>
#include <charconv>
#include <vector>

namespace tessera {

Expected<Region, std::string> parse_region(std::string_view text) {
    const std::string four = "expected x,y,w,h (four integers)";
    std::vector<int> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string_view part = text.substr(start, comma - start);
        int value = 0;
        const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
        if (part.empty() || ec != std::errc() || end != part.data() + part.size()) {
            return Unexpected{four};
        }
        parts.push_back(value);
        if (comma == text.size()) break;
        start = comma + 1;
    }
    if (parts.size() != 4) return Unexpected{four};
    const Region r{parts[0], parts[1], parts[2], parts[3]};
    if (r.x < 0 || r.y < 0) return Unexpected{std::string("x and y must be at least 0")};
    if (r.width < 1 || r.height < 1) return Unexpected{std::string("w and h must be at least 1")};
    return r;
}

}  // namespace tessera
