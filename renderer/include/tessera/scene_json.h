// Reading a scene from its JSON text (docs/scene-format.md).
#pragma once

#include <string_view>

#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/scene.h"
#include "tessera/scene_files.h"
#include "tessera/validate.h"

namespace tessera {

// Parses and validates a scene. The error names its place: line and column for malformed
// JSON, a JSON Pointer for anything else (unknown keys, wrong types, broken rules). The
// ValidScene is the proof that a World trusts, so the scene is validated once on its way.
// A mesh's OBJ text is read on up to `threads` threads, the calling one included (0: one per
// hardware thread); the scene and any error are the same whatever the count. The files the
// scene names by path (a mesh's "file", a material's "texture", and what an OBJ names) come
// from `files`, by their path relative to the scene; none without (a missing file is an
// invalid_scene error naming its JSON Pointer).
Expected<ValidScene, SceneError> parse_valid_scene(std::string_view json_text, int threads = 0,
                                                   const SceneFiles& files = {});

// The same, the scene handed out as a plain Scene (a World built from it validates it again).
Expected<Scene, SceneError> parse_scene(std::string_view json_text, int threads = 0,
                                        const SceneFiles& files = {});

}  // namespace tessera
