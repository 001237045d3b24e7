// Reading a scene from its JSON text (docs/scene-format.md).
#pragma once

#include <string_view>

#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera {

// Parses and validates a scene. The error names its place: line and column for malformed
// JSON, a JSON Pointer for anything else (unknown keys, wrong types, broken rules).
Expected<Scene, SceneError> parse_scene(std::string_view json_text);

}  // namespace tessera
