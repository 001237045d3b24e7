// A quick look at a model (`tessera render model.obj`, `tessera scene model.obj`): the scene
// that frames it, a camera at a three-quarter view of its bounding box, a key light, and a
// floor under it, the model named by file (docs/cli.md "A quick look at a model").
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "tessera/scene.h"
#include "tessera/vec3.h"

namespace tessera::client {

struct Bounds {
    Vec3 min, max;
};

// Whether a path names a model file rather than a scene: .obj, .ply, .stl, .gltf or .glb, in
// any case.
bool is_model_path(std::string_view path);

// The scene of the model alone, to read it and find its bounds: a plane, then one mesh naming
// `file` (at /objects/1, as in the framed scene).
std::string model_only_scene_json(std::string_view file);

// The box of every mesh's triangle corners (as the scene gives them, before any transform:
// the quick look's meshes have none); nothing when there is no triangle.
std::optional<Bounds> mesh_bounds(const Scene& scene);

// The framed scene as JSON text, for editing: 800x600, four samples a pixel; the camera looks
// at the box's centre from the front right, above (35 degrees round from +z toward +x, 25
// up), far enough that the box's bounding sphere fills most of a 40 degree view; a point
// light above the camera's left; a checker floor at the box's bottom; the model with its own
// materials. `file` is the model's path relative to where the scene will be.
std::string framed_scene_json(const Bounds& bounds, std::string_view file);

}  // namespace tessera::client
