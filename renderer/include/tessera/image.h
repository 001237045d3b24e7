// Linear float RGB images, and their conversion to 8-bit output.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tessera/region.h"
#include "tessera/scene.h"
#include "tessera/vec3.h"

namespace tessera {

// Row-major, top row first, three floats (linear R, G, B) a pixel.
class Image {
  public:
    Image() = default;
    Image(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    std::size_t pixel_count() const { return static_cast<std::size_t>(width_) * height_; }

    Color at(int x, int y) const;
    void set(int x, int y, const Color& c);
    const float* data() const { return rgb_.data(); }
    float* data() { return rgb_.data(); }

    // Copies `source` (whose top-left pixel lands at (x, y) here) into this image.
    void paste(const Image& source, int x, int y);
    // The pixels of `r`, which must lie inside this image.
    Image crop(const Region& r) const;

    friend bool operator==(const Image&, const Image&) = default;

  private:
    int width_ = 0;
    int height_ = 0;
    std::vector<float> rgb_;
};

// One 8-bit channel value for a linear value: clamped to [0, 1], then the transfer curve
// (the sRGB curve, or none), then rounded to the nearest of 0..255.
std::uint8_t to_8bit(float linear, Transfer transfer);

// The image as 8-bit RGB bytes, row-major, top row first.
std::vector<std::uint8_t> to_8bit(const Image& image, Transfer transfer);

// `count` values at once, each as to_8bit(value, transfer) gives it.
void to_8bit(const float* linear, std::size_t count, std::uint8_t* out, Transfer transfer);

}  // namespace tessera
