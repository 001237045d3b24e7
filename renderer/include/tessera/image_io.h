// Encoding images as files: PNG (8-bit RGB) and PFM (32-bit float linear RGB).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/image.h"
#include "tessera/scene.h"

namespace tessera {

enum class ImageFormat { png, pfm };

// PNG bytes of the image through the transfer curve. `threads`: at most this many encode
// (0: one per hardware thread); the bytes do not depend on it.
std::vector<std::uint8_t> encode_png(const Image& image, Transfer transfer, int threads = 0);

// 8-bit RGB pixels, row-major, top row first (what to_8bit() gives).
struct Rgb8Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;
};

// PNG bytes of 8-bit pixels: encode_png(image, t) is encode_png(Rgb8Image of to_8bit(image, t)),
// byte for byte, so tiles encoded apart can be stitched into the very file a whole render
// gives.
std::vector<std::uint8_t> encode_png(const Rgb8Image& image, int threads = 0);

// Reads an 8-bit RGB PNG back (stb_image); the error says why not.
Expected<Rgb8Image, std::string> decode_png(std::string_view bytes);

// Portable Float Map bytes ("PF", little-endian, bottom row first, as the format has it).
std::vector<std::uint8_t> encode_pfm(const Image& image);

std::vector<std::uint8_t> encode(const Image& image, ImageFormat format, Transfer transfer,
                                 int threads = 0);

// Reads PFM bytes back (three-channel "PF" only, either byte order); the error says why not.
Expected<Image, std::string> decode_pfm(std::string_view bytes);

}  // namespace tessera
