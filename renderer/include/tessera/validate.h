// The rules of the scene format that a well-typed Scene can still break.
#pragma once

#include <optional>

#include "tessera/error.h"
#include "tessera/scene.h"

namespace tessera {

// Largest render.max_depth a scene may ask for (the tracer recurses once per bounce).
inline constexpr int kMaxDepth = 1000;

// Largest rect light `adaptive` level: 17 x 17 probe rays, already more than most lights'
// samples, so a higher level could only cost more than it saves.
inline constexpr int kMaxLightAdaptive = 4;

// Returns the first rule the scene breaks, as an error naming the value's JSON Pointer in the
// scene's JSON form, or nothing when every rule holds.
std::optional<SceneError> validate(const Scene& scene);

}  // namespace tessera
