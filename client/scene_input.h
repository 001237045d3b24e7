// The scene a command names: read from a file or standard input, parsed and built, every
// failure turned into a Failure whose message names the file and the place in it.
#pragma once

#include <string>
#include <vector>

#include "failure.h"
#include "tessera/client/scene_id.h"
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

// A scene as read: its text (what servers are sent), the files it names as read from disk
// (sent beside it), and the scene parsed and validated from them (validated once: the World
// built from it trusts the proof).
struct SceneInput {
    std::string text;
    SceneFileParts files;
    ValidScene scene;
};

// The text of the scene at `path` ("-": standard input), unparsed. Throws Failure.
std::string read_scene_text(const std::string& path);

// Reads and parses the scene at `path` ("-": standard input): NFF when the path ends in .nff
// or the text starts with an NFF entity, else JSON; a mesh's OBJ text on up to `threads`
// threads (0: one per hardware thread). The files the scene names are read from its folder.
// A model's path (.obj, .ply, ...: quick_look.h) gives the scene that frames it, the model
// named by its file name beside it. Throws Failure.
SceneInput load_scene(const std::string& path, int threads = 0);

// What servers are sent for the scene at `path`: its text, and the files it names. A scene
// that may name none (disk_files.h) is read and not parsed (the servers validate it); one
// that may is parsed here to find its files. Throws Failure.
struct SceneForServers {
    std::string text;
    SceneFileParts files;
};
SceneForServers read_scene_for_servers(const std::string& path, int threads = 0);

// The scene that frames the model at `model`, as JSON text, naming the model by `reference`
// (its path relative to where the scene will be). What reading the model replaced or left
// out goes to `warnings` when given (its messages name the model's file). Throws Failure.
std::string framed_scene_text(const std::string& model, const std::string& reference,
                              int threads = 0, std::vector<SceneWarning>* warnings = nullptr);

// Builds the world on at most `threads` threads (0: the build's default); throws Failure,
// described as load_scene() does.
World build_world(const ValidScene& scene, const std::string& path, int threads);

}  // namespace tessera::client
