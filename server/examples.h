// The example scenes of GET /v1/examples, read once at start from one directory (the
// repository's scenes/): the server never reads a file a request names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"

namespace tessera::server {

struct Examples {
    std::string json = "{}";  // {"name": scene-object, ...}, names from the file names
    std::vector<std::string> names;
    std::vector<std::string> skipped;  // "file: why" for files that are not valid scenes
};

// Every NAME.json in `dir` that is a valid scene, by NAME; an unreadable directory is an
// error that names it.
Expected<Examples, std::string> load_examples(const std::string& dir);

// Where the scenes are when no flag or environment variable says: beside the binary
// (`scenes/`), in an installed tree (`../share/tessera/scenes`), in a build tree of this
// repository (`../../../scenes` from build/PRESET/server/), or the source tree it was built
// from. The first that exists; empty when none does.
std::string default_examples_dir();

}  // namespace tessera::server
