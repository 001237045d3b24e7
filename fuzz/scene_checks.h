// What every scene that a parser accepted must satisfy, shared by the scene-reading targets.
#pragma once

#include <algorithm>
#include <climits>

#include "fuzz_check.h"
#include "tessera/image_io.h"
#include "tessera/nff.h"
#include "tessera/render.h"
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
// validator misses) and renders, and its SPD procedure form is valid too ("works for any
// valid scene").
inline void check_accepted_scene(const Scene& scene) {
    FUZZ_CHECK(!validate(scene).has_value());
    if (triangle_count(scene) <= kMaxBuiltTriangles && scene.objects.size() <= kMaxBuiltObjects) {
        // Traced, not only built: a few pixels with the scene's values as given (colours,
        // intensities, sizes at the edges of what validate() allows), but with the costs cut
        // (one sample, three bounces, four shadow rays an area light) so that an input costs
        // microseconds; then encoded, which turns every float into a byte.
        Scene cheap = scene;
        cheap.render.samples = 1;
        cheap.render.adaptive.reset();
        cheap.render.max_depth = std::min(cheap.render.max_depth, 3);
        for (Light& light : cheap.lights) {
            if (auto* rect = std::get_if<RectLight>(&light))
                rect->samples = std::min(rect->samples, 4);
        }
        if (!validate(cheap)) {
            const World world(cheap);
            FUZZ_CHECK(world.info().triangles <= triangle_count(scene));
            const int w = std::min(cheap.image.width, 2);
            const int h = std::min(cheap.image.height, 2);
            RenderOptions options;
            options.region =
                Region{(cheap.image.width - w) / 2, (cheap.image.height - h) / 2, w, h};
            options.threads = 1;
            const RenderResult result = render(world, options);
            FUZZ_CHECK(result.image.width() == w && result.image.height() == h);
            encode(result.image, ImageFormat::png, cheap.render.transfer);
        }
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
