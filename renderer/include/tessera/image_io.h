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

// PNG bytes of the image through the transfer curve.
std::vector<std::uint8_t> encode_png(const Image& image, Transfer transfer);

// Portable Float Map bytes ("PF", little-endian, bottom row first, as the format has it).
std::vector<std::uint8_t> encode_pfm(const Image& image);

std::vector<std::uint8_t> encode(const Image& image, ImageFormat format, Transfer transfer);

// Reads PFM bytes back (three-channel "PF" only, either byte order); the error says why not.
Expected<Image, std::string> decode_pfm(std::string_view bytes);

}  // namespace tessera
