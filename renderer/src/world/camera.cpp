#include "world/camera.h"

#include "core/portable_math.h"

namespace tessera::detail {

Camera::Camera(const CameraSpec& spec, const ImageSpec& image)
    : position_(spec.position), width_(image.width), height_(image.height) {
    forward_ = normalize(spec.look_at - spec.position);
    // Right is forward x up: looking down -z with up +y, +x runs to the right.
    const Vec3 right = normalize(cross(forward_, spec.up));
    const Vec3 up = cross(right, forward_);
    double sin_half, cos_half;
    portable_sincos_degrees(spec.fov / 2, sin_half, cos_half);
    const double half_height = sin_half / cos_half;
    const double half_width = half_height * width_ / height_;
    right_ = right * half_width;
    up_ = up * half_height;
}

Ray Camera::ray(double x, double y) const {
    const double u = 2 * x / width_ - 1;   // -1 at the left edge, +1 at the right
    const double v = 1 - 2 * y / height_;  // +1 at the top edge, -1 at the bottom
    return {position_, normalize(forward_ + u * right_ + v * up_)};
}

}  // namespace tessera::detail
