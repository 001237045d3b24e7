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
    // Whether the region is not empty and lies inside an image of width x height (in 64 bits:
    // x + width may pass INT_MAX).
    bool fits_inside(int image_width, int image_height) const {
        return width > 0 && height > 0 && x >= 0 && y >= 0 &&
               static_cast<std::int64_t>(x) + width <= image_width &&
               static_cast<std::int64_t>(y) + height <= image_height;
    }
    friend bool operator==(const Region&, const Region&) = default;
};

}  // namespace tessera
