#include "scene/texture_reader.h"

#include <climits>
#include <cstdint>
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
// Textures only: file-local functions, the two formats the scene format accepts.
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

Expected<Texture, std::string> read_texture(std::string_view bytes) {
    if (bytes.size() > static_cast<std::size_t>(INT_MAX))
        return Unexpected{std::string("too large")};
    const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
    const int size = static_cast<int>(bytes.size());
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(data, size, &width, &height, &channels)) {
        return Unexpected{std::string("not a PNG or JPEG image (") + stbi_failure_reason() + ")"};
    }
    // Refuse absurd sizes before stb allocates them.
    if (static_cast<long long>(width) * height > kMaxTextureTexels) {
        return Unexpected{std::string("image too large (") + std::to_string(width) + " x " +
                          std::to_string(height) + ")"};
    }
    const std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(data, size, &width, &height, &channels, 3), stbi_image_free);
    if (!pixels) return Unexpected{std::string("cannot decode: ") + stbi_failure_reason()};
    Texture t;
    t.width = width;
    t.height = height;
    t.rgb.assign(pixels.get(), pixels.get() + static_cast<std::size_t>(width) * height * 3);
    return t;
}

}  // namespace tessera::detail
