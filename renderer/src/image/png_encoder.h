// The PNG encoder behind encode_png(): stb_image_write, with a banded deflate of our own.
#pragma once

#include <cstdint>
#include <vector>

namespace tessera::detail {

// The PNG bytes of `height` rows of `width` 8-bit RGB pixels (3 * width bytes a row, top row
// first), written by stb_image_write with every row Sub-filtered, its deflate done by
// deflate_in_bands() on up to `threads` threads (at least one). The bytes depend on the
// pixels only, never on `threads`. Throws std::invalid_argument for an empty size,
// std::bad_alloc when memory runs out.
std::vector<std::uint8_t> encode_png_rgb(const std::uint8_t* rgb, int width, int height,
                                         unsigned threads);

}  // namespace tessera::detail
