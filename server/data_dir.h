// Where the server finds a folder of its data (the example scenes, the charts) when no flag or
// environment variable says: one search, the same for each folder.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::server {

// The first of `candidates` that is a directory, made canonical; empty when none is.
std::string first_existing_dir(const std::vector<std::filesystem::path>& candidates);

// The folder `name`: beside the binary (`name/`), in an installed tree
// (`../share/tessera/name`), in a build tree of this repository (`../../../in_repo` from
// build/PRESET/server/), or `source_dir` (the source tree it was built from; may be empty).
// The first that exists; empty when none does.
std::string default_data_dir(std::string_view name, const std::filesystem::path& in_repo,
                             std::string_view source_dir);

}  // namespace tessera::server
