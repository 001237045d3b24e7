// Tiles rendered apart for a batch scheduler (one array task a tile) and stitched afterwards:
// which pixels tile I of N is, and what identifies a tile file (its sidecar, TILE.json).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "tessera/expected.h"
#include "tessera/image_io.h"
#include "tessera/region.h"

namespace tessera::client {

// Tile `index` of `tiles` of a width x height image: a band of whole rows, the bands as equal
// as whole rows allow (the first `height % tiles` one row taller). Needs 1 <= tiles <= height.
Region batch_tile(int width, int height, int tiles, int index);

// A 64-bit FNV-1a hash of the scene text: tiles of another scene have another hash (the text
// is what was rendered, so the same scene reformatted counts as another).
std::uint64_t scene_hash(std::string_view scene_text);

// What a tile file was rendered from, kept in the sidecar file TILE.json beside it.
struct TileIdentity {
    std::uint64_t scene_hash = 0;
    int tiles = 0, index = 0;   // tile `index` of `tiles`
    int width = 0, height = 0;  // the whole image
    Region region;              // the tile's pixels in it
    ImageFormat format = ImageFormat::png;

    friend bool operator==(const TileIdentity&, const TileIdentity&) = default;
};

// The sidecar's text, and back (the error names what is wrong).
std::string to_json(const TileIdentity& identity);
Expected<TileIdentity, std::string> parse_tile_identity(std::string_view json);

// The sidecar's path for a tile file.
inline std::string sidecar_path(const std::string& tile_path) {
    return tile_path + ".json";
}

}  // namespace tessera::client
