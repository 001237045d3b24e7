#include "world/bundle_cull.h"

#include <algorithm>
#include <cmath>

namespace tessera::detail {
namespace {

// A face of a pyramid: a point x is outside when dot(n, x) > d.
struct Face {
    Vec3 n;
    double d, length;
};

// Relative margin on top of the rays' own spread: the item tests' rounding puts a hit
// within about 1e-7 of the coordinates' size of the item's box (the float triangle test,
// with its rounded local origin, is the loosest), and the faces are rounded too. A hundred
// times that still culls nothing a ray could meet, and costs no culling worth having (a
// tenth of a millimetre on a scene of ten metres).
constexpr double kMargin = 1e-5;

// The size of a box's coordinates, which the margin is relative to.
double coordinate_size(const Aabb& box) {
    return std::max(max_component(abs(box.lo)), max_component(abs(box.hi)));
}

// Into `out`, the items whose boxes, grown by `grow` plus the margin (relative to `scale`
// and to the box), are not wholly outside one of the faces.
void items_inside(const WorldData& w, const Face* faces, int n_faces, double grow, double scale,
                  ItemList& out) {
    for (std::uint32_t i = 0; i < w.item_bounds.size(); ++i) {
        const Aabb& box = w.item_bounds[i];
        const double box_grow = grow + kMargin * (scale + coordinate_size(box));
        bool outside = false;
        for (int f = 0; f < n_faces && !outside; ++f) {
            const Vec3& n = faces[f].n;
            // The box corner deepest inside the face.
            const double nearest = n.x * (n.x > 0 ? box.lo.x : box.hi.x) +
                                   n.y * (n.y > 0 ? box.lo.y : box.hi.y) +
                                   n.z * (n.z > 0 ? box.lo.z : box.hi.z);
            outside = nearest - faces[f].d > box_grow * faces[f].length;  // NaN: kept
        }
        if (!outside) out.item[out.count++] = i;
    }
}

// An item's box grown by kMargin of its coordinates' size.
Aabb grown(const Aabb& box) {
    const double g = kMargin * coordinate_size(box);
    return {box.lo - Vec3{g, g, g}, box.hi + Vec3{g, g, g}};
}

}  // namespace

std::vector<std::uint64_t> item_neighbourhoods(const std::vector<Aabb>& item_bounds) {
    std::vector<Aabb> boxes(item_bounds.size());
    std::transform(item_bounds.begin(), item_bounds.end(), boxes.begin(), grown);
    std::vector<std::uint64_t> out(boxes.size(), 0);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        const Aabb& a = boxes[i];
        for (std::size_t j = 0; j < boxes.size(); ++j) {
            const Aabb& b = boxes[j];
            // Apart on some axis only when one box ends before the other begins (NaN: touching).
            bool apart = false;
            for (int k = 0; k < 3; ++k)
                apart = apart || a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k];
            if (!apart) out[i] |= std::uint64_t{1} << j;
        }
    }
    return out;
}

bool in_item_box(const WorldData& w, std::uint32_t item, const Vec3& p) {
    const Aabb box = grown(w.item_bounds[item]);
    for (int k = 0; k < 3; ++k) {
        if (!(p[k] >= box.lo[k] && p[k] <= box.hi[k])) return false;
    }
    return true;
}

bool items_toward_light(const WorldData& w, const Vec3& point, double slack,
                        const LightSource& light, ItemList& out) {
    out.count = 0;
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
    items_inside(w, faces, n_faces, 2 * slack, scale, out);
    return true;
}

bool items_along(const WorldData& w, const Ray* rays, int count, ItemList& out) {
    out.count = 0;
    if (w.item_bounds.empty() || count < 1) return false;
    const Vec3& o = rays[0].origin;
    Vec3 sum;
    for (int i = 0; i < count; ++i) {
        if (!(rays[i].origin == o)) return false;
        sum = sum + rays[i].dir;
    }
    // The pyramid about the rays' mean direction a: in the frame (e1, e2, a), each direction
    // d has the slopes x = d.e1 / d.a, y = d.e2 / d.a, and every point of its ray the same;
    // the four side faces are the least and greatest slopes, the fifth the plane behind o.
    const double sum_length = length(sum);
    if (!(sum_length > 0.5 * count)) return false;  // spread too wide (or NaN)
    const Vec3 a = sum / sum_length;
    const Vec3 helper = std::abs(a.x) < 0.5 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 e1 = normalize(cross(a, helper));
    const Vec3 e2 = cross(a, e1);
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int i = 0; i < count; ++i) {
        const Vec3& d = rays[i].dir;
        const double z = dot(d, a);
        if (!(z > 0.25)) return false;
        const double x = dot(d, e1) / z, y = dot(d, e2) / z;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
    }
    // Slopes widened for their rounding (they are at most 4 in size).
    const double wide = 1e-9;
    x0 -= wide, y0 -= wide, x1 += wide, y1 += wide;
    const Vec3 normals[5] = {e1 - x1 * a, x0 * a - e1, e2 - y1 * a, y0 * a - e2, -a};
    Face faces[5];
    for (int f = 0; f < 5; ++f)
        faces[f] = {normals[f], dot(normals[f], o), length(normals[f])};
    items_inside(w, faces, 5, 0, max_component(abs(o)), out);
    return true;
}

}  // namespace tessera::detail
