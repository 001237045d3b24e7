// Which renderer drew an image. Tiles of two builds may differ in their last bits (another
// source, another compiler), so a client stitching tiles from several servers compares these
// before it mixes them (docs/distributed.md, "Builds").
#pragma once

#include <string_view>

namespace tessera {

// The project's version: "0.1.0".
std::string_view version();

// The renderer's sources and compiler: "renderer 1a2b3c4d5e6f, gcc 12.2.0", the hex a hash of
// every file of renderer/ as built (renderer/build_id.cmake).
std::string_view build();

}  // namespace tessera
