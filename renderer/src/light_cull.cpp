#include "light_cull.h"

#include <algorithm>
#include <cmath>

namespace tessera::detail {
namespace {

// A face of the pyramid: a point x is outside when dot(n, x) > d.
struct Face {
    Vec3 n;
    double d, length;
};

// Relative margin on top of the rays' own spread: the item tests' rounding puts a hit
// within about 1e-7 of the coordinates' size of the item's box (the float triangle test,
// with its rounded local origin, is the loosest), and the face normals are rounded too.
// A hundred times that still culls nothing a ray could meet, and costs no culling worth
// having (a tenth of a millimetre on a scene of ten metres).
constexpr double kMargin = 1e-5;

}  // namespace

bool items_toward_light(const WorldData& w, const Vec3& point, double slack,
                        const LightSource& light, std::vector<std::uint32_t>& out) {
    out.clear();
    if (w.item_bounds.empty() || !light.area) return false;
    const Vec3 corner[4] = {light.position, light.position + light.edge_u,
                            light.position + light.edge_u + light.edge_v,
                            light.position + light.edge_v};
    double scale = max_component(abs(point));
    for (const Vec3& c : corner)
        scale = std::max(scale, max_component(abs(c)));

    // The faces, each oriented so that the pyramid lies on its inner side: the light's own
    // plane, and the four through the point and an edge of the rectangle. A face too thin to
    // orient (the point nearly on its line) is left out, which only culls less.
    Face faces[5];
    int n_faces = 0;
    const Vec3 rect_n = cross(light.edge_u, light.edge_v);
    const double side = dot(rect_n, point - corner[0]);
    if (!(std::abs(side) > 1e-6 * length(rect_n) * length(point - corner[0]))) return false;
    const Vec3 back = side > 0 ? -rect_n : rect_n;
    faces[n_faces++] = {back, dot(back, corner[0]), length(back)};
    for (int k = 0; k < 4; ++k) {
        const Vec3 a = corner[k] - point, b = corner[(k + 1) % 4] - point;
        Vec3 n = cross(a, b);
        const double len = length(n);
        if (!(len > 1e-6 * length(a) * length(b))) continue;
        if (dot(n, corner[(k + 2) % 4] - point) > 0) n = -n;
        faces[n_faces++] = {n, dot(n, point), len};
    }

    // A ray's points lie within 2 * slack of the pyramid: its origin is within slack of the
    // point, and it runs at most slack past the light's plane (its direction is the point's).
    for (std::uint32_t i = 0; i < w.item_bounds.size(); ++i) {
        const Aabb& box = w.item_bounds[i];
        const double grow = 2 * slack + kMargin * (scale + std::max(max_component(abs(box.lo)),
                                                                    max_component(abs(box.hi))));
        bool outside = false;
        for (int f = 0; f < n_faces && !outside; ++f) {
            const Vec3& n = faces[f].n;
            // The box corner deepest inside the face.
            const double nearest = n.x * (n.x > 0 ? box.lo.x : box.hi.x) +
                                   n.y * (n.y > 0 ? box.lo.y : box.hi.y) +
                                   n.z * (n.z > 0 ? box.lo.z : box.hi.z);
            outside = nearest - faces[f].d > grow * faces[f].length;  // NaN: kept
        }
        if (!outside) out.push_back(i);
    }
    return true;
}

}  // namespace tessera::detail
