// Putting batch tiles together into the image a one-piece render gives, byte for byte.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"
#include "tessera/image_io.h"
#include "tessera/scene.h"

namespace tessera::client {

// Reads the tile files (and their sidecars) of `scene_text` (parsed as `scene`) and encodes
// the whole image in `format`. Refuses, naming the file: a tile missing from 0..N-1 or given
// twice, one from another scene, tiling, size or format (PNG tiles stitch into PNG, PFM tiles
// into PFM), a sidecar that is missing or unreadable, pixels that do not match it.
Expected<std::vector<std::uint8_t>, std::string> stitch(std::string_view scene_text,
                                                        const Scene& scene,
                                                        const std::vector<std::string>& tiles,
                                                        ImageFormat format);

}  // namespace tessera::client
