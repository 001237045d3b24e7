#include "tessera/client/stitch.h"

#include <fstream>
#include <sstream>

#include "tessera/client/batch_tile.h"
#include "tessera/image.h"

namespace tessera::client {
namespace {

std::optional<std::string> read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

Expected<std::vector<std::uint8_t>, std::string> stitch(std::string_view scene_text,
                                                        const Scene& scene,
                                                        const std::vector<std::string>& tiles,
                                                        ImageFormat format) {
    const int width = scene.image.width, height = scene.image.height;
    const std::uint64_t hash = scene_hash(scene_text);
    if (tiles.empty()) return Unexpected{std::string("no tiles given")};
    std::vector<std::string> by_index;
    int count = 0;
    Rgb8Image rgb8{width, height, {}};
    Image floats;
    if (format == ImageFormat::png) {
        rgb8.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0);
    } else {
        floats = Image(width, height);
    }
    for (const std::string& path : tiles) {
        const auto sidecar = read_file(sidecar_path(path));
        if (!sidecar)
            return Unexpected{path + ": its description " + sidecar_path(path) + " is missing"};
        auto id = parse_tile_identity(*sidecar);
        if (!id) return Unexpected{sidecar_path(path) + ": " + id.error()};
        if (id->scene_hash != hash) return Unexpected{path + ": a tile of another scene"};
        if (id->width != width || id->height != height) {
            return Unexpected{path + ": a tile of a " + std::to_string(id->width) + "x" +
                              std::to_string(id->height) + " image, not " + std::to_string(width) +
                              "x" + std::to_string(height)};
        }
        if (count == 0) {
            count = id->tiles;
            if (count < 1 || count > height) return Unexpected{path + ": bad tile count"};
            by_index.assign(static_cast<std::size_t>(count), "");
        } else if (id->tiles != count) {
            return Unexpected{path + ": a tile of " + std::to_string(id->tiles) + " tiles, not " +
                              std::to_string(count)};
        }
        if (id->format != format) {
            return Unexpected{path + ": a " +
                              std::string(id->format == ImageFormat::png ? "PNG" : "PFM") +
                              " tile; PNG tiles stitch into PNG, PFM tiles into PFM"};
        }
        if (id->index < 0 || id->index >= count ||
            id->region != batch_tile(width, height, count, id->index)) {
            return Unexpected{path + ": not tile " + std::to_string(id->index) + " of this tiling"};
        }
        if (!by_index[id->index].empty()) {
            return Unexpected{path + ": tile " + std::to_string(id->index) +
                              " is given twice (also " + by_index[id->index] + ")"};
        }
        by_index[id->index] = path;
        const auto bytes = read_file(path);
        if (!bytes) return Unexpected{path + ": cannot read it"};
        const Region& r = id->region;
        if (format == ImageFormat::png) {
            auto tile = decode_png(*bytes);
            if (!tile) return Unexpected{path + ": " + tile.error()};
            if (tile->width != r.width || tile->height != r.height) {
                return Unexpected{path + ": its pixels do not match its description"};
            }
            for (int y = 0; y < r.height; ++y) {
                std::copy_n(&tile->rgb[static_cast<std::size_t>(y) * r.width * 3], r.width * 3,
                            &rgb8.rgb[(static_cast<std::size_t>(r.y + y) * width + r.x) * 3]);
            }
        } else {
            auto tile = decode_pfm(*bytes);
            if (!tile) return Unexpected{path + ": " + tile.error()};
            if (tile->width() != r.width || tile->height() != r.height) {
                return Unexpected{path + ": its pixels do not match its description"};
            }
            floats.paste(*tile, r.x, r.y);
        }
    }
    for (int i = 0; i < count; ++i) {
        if (by_index[i].empty()) {
            return Unexpected{"tile " + std::to_string(i) + " of " + std::to_string(count) +
                              " is missing"};
        }
    }
    return format == ImageFormat::png ? encode_png(rgb8) : encode_pfm(floats);
}

}  // namespace tessera::client
