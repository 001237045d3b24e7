// Test helper: the example scenes of the repository, read and parsed.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tessera/scene_json.h"

namespace tessera::testing {

inline std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The JSON scene at `path`; fails the test if it does not parse.
inline Scene read_scene(const std::string& path) {
    auto parsed = parse_scene(read_file(path));
    EXPECT_TRUE(parsed.has_value()) << path << ": " << (parsed ? "" : parsed.error().message);
    return parsed ? std::move(parsed).value() : Scene{};
}

// The scene in scenes/NAME.json; fails the test if it does not parse.
inline Scene example_scene(const std::string& name) {
    return read_scene(std::string(TESSERA_SCENES_DIR) + "/" + name + ".json");
}

}  // namespace tessera::testing
