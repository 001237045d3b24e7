// Reading a scene from its JSON text (docs/scene-format.md).
#pragma once

#include <string_view>

#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/scene.h"
#include "tessera/validate.h"

namespace tessera {

// Parses and validates a scene. The error names its place: line and column for malformed
// JSON, a JSON Pointer for anything else (unknown keys, wrong types, broken rules). The
// ValidScene is the proof that a World trusts, so the scene is validated once on its way.
Expected<ValidScene, SceneError> parse_valid_scene(std::string_view json_text);

// The same, the scene handed out as a plain Scene (a World built from it validates it again).
Expected<Scene, SceneError> parse_scene(std::string_view json_text);

}  // namespace tessera
