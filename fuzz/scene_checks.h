// What every scene that a parser accepted must satisfy, shared by the scene-reading targets.
#pragma once

#include <climits>

#include "fuzz_check.h"
#include "tessera/nff.h"
#include "tessera/scene.h"
#include "tessera/validate.h"
#include "tessera/world.h"

namespace tessera::fuzz {

// Scenes up to this size are built into a World on every input: big enough for every shape
// and material path, small enough to keep thousands of executions a second.
inline constexpr std::uint64_t kMaxBuiltTriangles = 4096;
inline constexpr std::size_t kMaxBuiltObjects = 4096;

// A parsed scene is a valid one (the parsers validate before they return), it builds (World
// throws for nothing but what validate() refuses, so an exception here is a rule the
// validator misses), and its SPD procedure form is valid too ("works for any valid scene").
inline void check_accepted_scene(const Scene& scene) {
    FUZZ_CHECK(!validate(scene).has_value());
    if (triangle_count(scene) <= kMaxBuiltTriangles && scene.objects.size() <= kMaxBuiltObjects) {
        const World world(scene);
        FUZZ_CHECK(world.info().triangles <= triangle_count(scene));
    }
    if (scene.image.width < INT_MAX && scene.image.height < INT_MAX) {
        FUZZ_CHECK(!validate(spd_procedure(scene)).has_value());
    }
}

// A refusal says what is wrong, and where when the text has places.
inline void check_refusal(const SceneError& e) {
    FUZZ_CHECK(!e.message.empty());
    FUZZ_CHECK(e.line >= 0 && e.column >= 0);
    FUZZ_CHECK(e.path.empty() || e.path.front() == '/');
    if (e.code == ErrorCode::malformed_json || e.code == ErrorCode::malformed_nff) {
        FUZZ_CHECK(e.line > 0);
    }
}

}  // namespace tessera::fuzz
