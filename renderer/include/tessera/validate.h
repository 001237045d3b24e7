// The rules of the scene format that a well-typed Scene can still break.
#pragma once

#include <optional>
#include <utility>

#include "tessera/error.h"
#include "tessera/expected.h"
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

// A scene that validate() has passed, lent out read-only so that it stays valid: a World built
// from one does not check it again. Only validated() makes one (the parsers through it).
class ValidScene {
  public:
    // The default Scene: every field has a default, and {"objects": []} is a valid scene.
    ValidScene() = default;
    const Scene& scene() const { return scene_; }
    // The scene back, to edit: a World built from the edited Scene validates it again.
    Scene release() && { return std::move(scene_); }

  private:
    explicit ValidScene(Scene&& scene) : scene_(std::move(scene)) {}
    friend Expected<ValidScene, SceneError> validated(Scene&& scene);
    Scene scene_;
};

// validate(), keeping the proof: the scene moves into the ValidScene, or, when it breaks a
// rule, stays where it was (for a caller that restates the error, as the NFF reader does).
Expected<ValidScene, SceneError> validated(Scene&& scene);

}  // namespace tessera
