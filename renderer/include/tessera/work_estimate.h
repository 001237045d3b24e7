// The most rays a render can trace, known before it starts: a pixel's ray tree can grow as
// 2^max_depth, so what a scene costs is weighed before any of it is traced (a server refuses
// a request over its limit). docs/scene-format.md, "Work", says how it is counted.
#pragma once

#include <cstdint>

#include "tessera/scene.h"

namespace tessera {

// An upper bound on the rays of every kind (RenderStats::rays()) that one camera sample of
// the scene traces: the largest ray tree its materials, max_depth and min_weight allow, each
// node one ray plus, where a material takes light, every shadow ray of every light. At least 1.
double worst_case_rays_per_sample(const Scene& scene);

// An upper bound on RenderStats::rays() of a render of `pixels` pixels of the (valid) scene,
// whatever the region, tile size and threads: pixels x the most camera samples a pixel can
// take x worst_case_rays_per_sample(). With adaptive sampling a pixel counts max_samples
// plus 8 x samples: the first batches of its neighbours that a tile of one pixel also
// traces. A double: it may exceed 2^64, and is infinity past the doubles' range.
double worst_case_rays(const Scene& scene, std::uint64_t pixels);

}  // namespace tessera
