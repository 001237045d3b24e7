// The PNG encoder behind encode_png(): 8-bit RGB rows, Sub-filtered, deflated in bands.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace tessera::detail {

// Gives row y's 3 * width bytes: a pointer to them, which may be `scratch` (3 * width bytes
// to write them into) or bytes of its own that stay valid until encode_png_rows returns.
using PngRowSource = std::function<const std::uint8_t*(int y, std::uint8_t* scratch)>;

// The PNG bytes of `height` rows of `width` pixels, with up to `threads` threads (at least
// one). The bytes depend on the pixels only, never on `threads`. Throws std::invalid_argument
// for an empty size, std::bad_alloc when memory runs out.
std::vector<std::uint8_t> encode_png_rows(int width, int height, const PngRowSource& row,
                                          unsigned threads);

}  // namespace tessera::detail
