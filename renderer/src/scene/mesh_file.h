// A mesh that a scene names by file ({"type": "mesh", "file": "models/spider.obj"}), and the
// materials and textures an OBJ brings along (its mtllib files, their map_Kd images).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tessera/expected.h"
#include "tessera/scene.h"
#include "tessera/scene_files.h"

namespace tessera::detail {

struct MeshFileError {
    std::string message;  // place first: "models/spider.obj line 12: ..."
    int line = 0;         // in the file that has it, 0 for none
};

// Where the mesh's files go and what reading them changed: textures by their scene path,
// warnings as sentences naming the file (the caller adds the object's JSON Pointer).
struct MeshFileContext {
    const SceneFiles& files;
    int threads = 0;  // for the OBJ reader
    std::map<std::string, Texture>& textures;
    std::vector<std::string>& warnings;
};

// Reads the mesh file at `path` (a scene path, already accepted: relative_path.h), by its
// extension: .obj (then its materials, as attach_materials), .ply.
Expected<Mesh, MeshFileError> read_mesh_file(const std::string& path, MeshFileContext& context);

// Fills mesh.materials from its mtllib files, found relative to `folder` (the OBJ's folder
// within the scene, "" at the top), and the textures their map_Kd name. What cannot be read
// is a warning and renders with the default material: a missing mtllib, a usemtl that no
// library defines, a texture missing or not an image. A malformed MTL is an error.
Expected<bool, MeshFileError> attach_materials(Mesh& mesh, const std::string& folder,
                                               MeshFileContext& context);

}  // namespace tessera::detail
