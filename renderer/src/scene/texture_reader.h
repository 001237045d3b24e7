// A texture's file (PNG or JPEG) into its 8-bit sRGB texels.
#pragma once

#include <string>
#include <string_view>

#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera::detail {

// Largest texture read, in texels (a 16k x 16k image): a World holds it as linear floats.
inline constexpr long long kMaxTextureTexels = 1LL << 28;

// Decodes PNG or JPEG bytes (stb_image) into RGB texels, grey and alpha images included (the
// alpha dropped); the error says why not.
Expected<Texture, std::string> read_texture(std::string_view bytes);

}  // namespace tessera::detail
