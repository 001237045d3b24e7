// The benchmark data behind the web page's chart tab (GET /v1/charts/speed-accuracy): the
// speed-against-accuracy measurements of bench/, read once at start from one directory (the
// repository's docs/charts/). The server never reads a file a request names.
#pragma once

#include <string>

#include "tessera/expected.h"

namespace tessera::server {

struct Charts {
    // speed-accuracy.json as compact JSON text; empty when there is none.
    std::string speed_accuracy;
    // Why there is none: the message of the route's 404.
    std::string missing =
        "no benchmark data yet: the server was started without a charts directory";
};

// The charts of `dir`. A missing or unreadable speed-accuracy.json is no error (the bench may
// not have run): `missing` says why, and the route answers 404. A `dir` that is not a readable
// directory is an error that names it.
Expected<Charts, std::string> load_charts(const std::string& dir);

// Where the charts are when no flag or environment variable says: beside the binary
// (`charts/`), in an installed tree (`../share/tessera/charts`), in a build tree of this
// repository (`../../../docs/charts` from build/PRESET/server/), or the source tree it was
// built from. The first that exists; empty when none does.
std::string default_charts_dir();

}  // namespace tessera::server
