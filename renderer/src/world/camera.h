// The pinhole camera of the scene format: vertical field of view, pixel (i, j) covering
// [i, i+1) x [j, j+1) of the raster with j counted from the top row.
#pragma once

#include "core/ray.h"
#include "tessera/scene.h"

namespace tessera::detail {

class Camera {
  public:
    Camera() = default;
    Camera(const CameraSpec& spec, const ImageSpec& image);

    // The ray through raster point (x, y), in pixel units from the top-left corner.
    Ray ray(double x, double y) const;

  private:
    Vec3 position_;
    Vec3 forward_;
    Vec3 right_;  // scaled: half the image width on the image plane at distance 1
    Vec3 up_;     // scaled: half the image height
    double width_ = 1, height_ = 1;
};

}  // namespace tessera::detail
