#include "scene/mesh_transform.h"

#include "core/portable_math.h"

namespace tessera::detail {
namespace {

using Mat3 = double[3][3];

void multiply(const Mat3& a, const Mat3& b, Mat3& out) {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            out[i][j] = r[i][j];
}

// Right-handed rotation by `degrees` about coordinate axis `axis`.
void rotation(int axis, double degrees, Mat3& out) {
    double s, c;
    portable_sincos_degrees(degrees, s, c);
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            out[r][k] = r == k ? 1.0 : 0.0;
    out[i][i] = c;
    out[i][j] = -s;
    out[j][i] = s;
    out[j][j] = c;
}

Vec3 apply(const Mat3& m, const Vec3& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

}  // namespace

Affine::Affine(const MeshTransform& t) : translate_(t.translate) {
    Mat3 rot, step;
    rotation(0, t.rotate.x, rot);
    rotation(1, t.rotate.y, step);
    multiply(step, rot, rot);
    rotation(2, t.rotate.z, step);
    multiply(step, rot, rot);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            m_[i][j] = rot[i][j] * t.scale[j];
            normal_[i][j] = rot[i][j] / t.scale[j];
        }
    }
    mirrors_ = (t.scale.x < 0) != ((t.scale.y < 0) != (t.scale.z < 0));
}

Vec3 Affine::point(const Vec3& p) const {
    return apply(m_, p) + translate_;
}

Vec3 Affine::normal(const Vec3& n) const {
    return apply(normal_, n);
}

}  // namespace tessera::detail
