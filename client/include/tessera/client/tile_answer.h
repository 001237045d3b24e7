// What a server's answer for one tile may be, checked before it is kept or decoded: a server
// is not trusted to send an image of the size asked for, or of a sane length.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "tessera/image_io.h"

namespace tessera::client {

// The most bytes a width x height tile's file can take in `format` (after any
// Content-Encoding is undone); a longer answer is refused as it arrives.
std::size_t max_tile_bytes(ImageFormat format, int width, int height);

// The most bytes of an answer that is not a tile (an error's JSON).
constexpr std::size_t kMaxErrorBytes = 64 * 1024;

// Why the start of `bytes` is not the header of a width x height file in `format` (PNG: the
// signature and IHDR; PFM: its text header), or nothing when it is. Looks at the header
// alone, so that nothing is allocated for a size that was not asked for.
std::optional<std::string> check_tile_header(ImageFormat format, std::string_view bytes, int width,
                                             int height);

}  // namespace tessera::client
