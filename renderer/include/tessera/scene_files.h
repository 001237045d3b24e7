// The files a scene names by a relative path: a mesh's "file", an OBJ's mtllib, a texture.
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace tessera {

// The bytes of the file at `path` (relative, already checked: neither absolute nor with a
// ".." part, '/' as the separator), or nullopt where there is none. The CLI reads them from
// disk beside the scene file; the server from the parts of a multipart request, never from
// its own disk. An empty SceneFiles has no files at all.
using SceneFiles = std::function<std::optional<std::string>(const std::string& path)>;

}  // namespace tessera
