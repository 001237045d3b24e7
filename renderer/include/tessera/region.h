// A rectangle of pixels of an image.
#pragma once

#include <cstdint>

namespace tessera {

struct Region {
    int x = 0;  // left column
    int y = 0;  // top row (rows count from the top)
    int width = 0;
    int height = 0;

    std::int64_t pixel_count() const { return static_cast<std::int64_t>(width) * height; }
    bool contains(int px, int py) const {
        return px >= x && py >= y && px - x < width && py - y < height;
    }
    friend bool operator==(const Region&, const Region&) = default;
};

}  // namespace tessera
