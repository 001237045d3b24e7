// A rectangle of pixels of an image.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "tessera/expected.h"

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

// "x,y,w,h" (four decimal integers, x, y >= 0, w, h >= 1), as the CLI's --region and the
// HTTP API's region= take it; the error is the reason alone, for the caller to prefix with
// where the text came from. Whether it fits an image is the caller's to check.
Expected<Region, std::string> parse_region(std::string_view text);

}  // namespace tessera
