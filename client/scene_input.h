// The scene a command names: read from a file or standard input, parsed and built, every
// failure turned into a Failure whose message names the file and the place in it.
#pragma once

#include <string>

#include "failure.h"
#include "tessera/error.h"
#include "tessera/scene.h"
#include "tessera/validate.h"
#include "tessera/world.h"

namespace tessera::client {

// The name messages use for a scene path ("<stdin>" for "-").
std::string display_name(const std::string& path);

// "FILE:LINE:COLUMN: what" for malformed JSON (as compilers write it, so that editors can
// jump there), "FILE: /json/pointer: what" for a broken rule, "FILE:LINE: entity: what" for
// anything wrong in an NFF file.
std::string describe(const std::string& name, const SceneError& e);

// A scene as read: its text (what servers are sent) and the scene parsed and validated from it
// (validated once: the World built from it trusts the proof).
struct SceneInput {
    std::string text;
    ValidScene scene;
};

// The text of the scene at `path` ("-": standard input), unparsed. Throws Failure.
std::string read_scene_text(const std::string& path);

// Reads and parses the scene at `path` ("-": standard input): NFF when the path ends in .nff
// or the text starts with an NFF entity, else JSON; a mesh's OBJ text on up to `threads`
// threads (0: one per hardware thread). Throws Failure.
SceneInput load_scene(const std::string& path, int threads = 0);

// Builds the world on at most `threads` threads (0: the build's default); throws Failure,
// described as load_scene() does.
World build_world(const ValidScene& scene, const std::string& path, int threads);

}  // namespace tessera::client
