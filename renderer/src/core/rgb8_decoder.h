// PNG and JPEG bytes into 8-bit RGB pixels: the one stb_image of the renderer, for the tiles
// the client stitches (PNG) and for textures (PNG or JPEG).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"

namespace tessera::detail {

struct Rgb8Pixels {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  // width * height * 3, top row first
};

enum class Rgb8Formats { png, png_or_jpeg };

// Why bytes were not decoded: larger than stb reads (2 GiB), none of the formats asked for
// (`detail`: stb's reason), more than the pixels allowed (`detail`: "W x H", found before
// stb allocates them), or not decodable (`detail`: stb's reason).
struct Rgb8Error {
    enum class Kind { too_many_bytes, not_an_image, too_many_pixels, undecodable };
    Kind kind;
    std::string detail;
};

// Grey and alpha images come out as RGB (the alpha dropped).
Expected<Rgb8Pixels, Rgb8Error> decode_rgb8(std::string_view bytes, Rgb8Formats formats,
                                            long long max_pixels);

}  // namespace tessera::detail
