#include "tessera/render_stats.h"

namespace tessera {

RenderStats& RenderStats::operator+=(const RenderStats& o) {
    samples += o.samples;
    camera_rays += o.camera_rays;
    camera_hits += o.camera_hits;
    shadow_rays += o.shadow_rays;
    reflection_rays += o.reflection_rays;
    refraction_rays += o.refraction_rays;
    return *this;
}

}  // namespace tessera
