// What a server says of a scene it keeps (the JSON of GET and PUT /v1/scenes/{id}).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/scene.h"

namespace tessera::client {

struct SceneInfo {
    std::string id;
    int width = 0, height = 0;
    std::uint64_t triangles = 0, bytes = 0;
    double build_ms = 0;
    bool kept = true;  // false: over the server's budget, so tiles must carry the scene
    int samples = 1;   // camera samples a pixel, when the server says
    int lights = 1;    // shadow rays a hit, near enough: the lights, when the server says
    // What reading the scene replaced or left out, as the server says ("warnings"), and how
    // many more it left out of that list ("warnings_more").
    std::vector<SceneWarning> warnings;
    std::uint64_t warnings_more = 0;
};

// The scene's JSON, or nothing when it is not that (no id, no positive size).
std::optional<SceneInfo> parse_scene_info(std::string_view json);

}  // namespace tessera::client
