#include "scene/texture_reader.h"

#include <utility>

#include "core/rgb8_decoder.h"

namespace tessera::detail {

Expected<Texture, std::string> read_texture(std::string_view bytes) {
    auto pixels = decode_rgb8(bytes, Rgb8Formats::png_or_jpeg, kMaxTextureTexels);
    if (!pixels) {
        const std::string& detail = pixels.error().detail;
        switch (pixels.error().kind) {
            case Rgb8Error::Kind::too_many_bytes:
                return Unexpected{std::string("too large")};
            case Rgb8Error::Kind::not_an_image:
                return Unexpected{"not a PNG or JPEG image (" + detail + ")"};
            case Rgb8Error::Kind::too_many_pixels:
                return Unexpected{"image too large (" + detail + ")"};
            case Rgb8Error::Kind::undecodable:
                return Unexpected{"cannot decode: " + detail};
        }
    }
    Texture t;
    t.width = pixels->width;
    t.height = pixels->height;
    t.rgb = std::move(pixels->rgb);
    return t;
}

}  // namespace tessera::detail
