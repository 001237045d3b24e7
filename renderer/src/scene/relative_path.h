// The paths a scene names its files by (a mesh's "file", a material's "texture", an OBJ's
// mtllib and map_Kd): relative, inside the folder of the scene, '/' as the separator.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace tessera::detail {

// Why `path`, as a scene's JSON names it, is refused (absolute, a ".." part, empty, a NUL),
// or nothing when it is a path SceneFiles may be asked for. "./" parts and repeated slashes
// are dropped by scene_path().
std::optional<std::string> refused_scene_path(std::string_view path);

// `path` (already accepted) with "." parts and repeated slashes dropped.
std::string scene_path(std::string_view path);

// The folder of a scene path, with its trailing '/' ("" for a file at the top).
std::string folder_of(std::string_view path);

// A reference from inside a file in `folder` (an OBJ's mtllib, an MTL's map_Kd) as a path
// relative to the scene: exporters write '\' too, and "..", which may climb back up inside
// the scene's folder; nothing where it is absolute ("/x", "C:\x") or climbs out of it.
std::optional<std::string> resolve_reference(std::string_view folder, std::string_view reference);

}  // namespace tessera::detail
