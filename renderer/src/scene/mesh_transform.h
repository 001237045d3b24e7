// A mesh's transform: scale, then rotation about x, y and z, then translation.
#pragma once

#include "tessera/scene.h"

namespace tessera::detail {

class Affine {
  public:
    explicit Affine(const MeshTransform& t);

    Vec3 point(const Vec3& p) const;
    // Normals go through the inverse transpose, so they stay perpendicular to the surface
    // under non-uniform scale. Not normalised.
    Vec3 normal(const Vec3& n) const;
    // A mirroring transform (negative determinant) turns counter-clockwise triangles
    // clockwise; the world swaps their winding back so that the front stays the front.
    bool mirrors() const { return mirrors_; }

  private:
    double m_[3][3];       // rotation times scale
    double normal_[3][3];  // rotation times inverse scale
    Vec3 translate_;
    bool mirrors_ = false;
};

}  // namespace tessera::detail
