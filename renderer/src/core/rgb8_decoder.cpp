#include "core/rgb8_decoder.h"

#include <climits>
#include <cstring>
#include <memory>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-qual"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#endif
// The two formats anything reads (file-local functions).
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace tessera::detail {

Expected<Rgb8Pixels, Rgb8Error> decode_rgb8(std::string_view bytes, Rgb8Formats formats,
                                            long long max_pixels) {
    if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
        return Unexpected{Rgb8Error{Rgb8Error::Kind::too_many_bytes, {}}};
    }
    const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
    const int size = static_cast<int>(bytes.size());
    static constexpr char kPngSignature[] = "\x89PNG\r\n\x1a\n";
    if (formats == Rgb8Formats::png &&
        (bytes.size() < 8 || std::memcmp(bytes.data(), kPngSignature, 8) != 0)) {
        // What stb_image built for PNG alone would say of any other bytes.
        return Unexpected{Rgb8Error{Rgb8Error::Kind::not_an_image, "unknown image type"}};
    }
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(data, size, &width, &height, &channels)) {
        return Unexpected{Rgb8Error{Rgb8Error::Kind::not_an_image, stbi_failure_reason()}};
    }
    if (static_cast<long long>(width) * height > max_pixels) {
        return Unexpected{Rgb8Error{Rgb8Error::Kind::too_many_pixels,
                                    std::to_string(width) + " x " + std::to_string(height)}};
    }
    const std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(data, size, &width, &height, &channels, 3), stbi_image_free);
    if (!pixels) return Unexpected{Rgb8Error{Rgb8Error::Kind::undecodable, stbi_failure_reason()}};
    Rgb8Pixels out;
    out.width = width;
    out.height = height;
    out.rgb.assign(pixels.get(), pixels.get() + static_cast<std::size_t>(width) * height * 3);
    return out;
}

}  // namespace tessera::detail
