#include "scene/face_triangulation.h"

namespace tessera::detail {
namespace {

double orient(const Point2D& a, const Point2D& b, const Point2D& c) {
    return (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
}

bool same(const Point2D& a, const Point2D& b) {
    return a.u == b.u && a.v == b.v;
}

}  // namespace

const std::vector<FaceTriangulator::Corners>& FaceTriangulator::triangulate(
    const std::vector<Vec3>& points) {
    const std::size_t n = points.size();
    triangles_.clear();
    if (n < 3) return triangles_;
    if (n == 4 && quad_is_fan(points[0], points[1], points[2], points[3])) {
        fan(n);
        return triangles_;
    }
    const Vec3 normal = newell_normal(points);
    if (n == 3 || normal == Vec3{0, 0, 0} || n > kMaxEarClipCorners) {
        fan(n);
        return triangles_;
    }
    // Projected onto the plane its normal points away from most, the face turns
    // counter-clockwise: (u, v) is (y, z), (x, z) or (x, y), and (x, z) turns the other way.
    int axis_u, axis_v;
    projection_axes(normal, axis_u, axis_v);
    const int drop = 3 - axis_u - axis_v;
    const bool flip = (normal[drop] < 0) != (drop == 1);
    flat_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double v = points[i][axis_v];
        flat_[i] = {points[i][axis_u], flip ? -v : v};
    }
    bool convex = true;
    for (std::size_t i = 0; i < n && convex; ++i)
        convex = orient(flat_[(i + n - 1) % n], flat_[i], flat_[(i + 1) % n]) >= 0;
    if (convex) {
        fan(n);
    } else {
        ear_clip(n);
    }
    return triangles_;
}

void FaceTriangulator::fan(std::size_t n) {
    for (std::uint32_t k = 1; k + 1 < n; ++k)
        triangles_.push_back({0, k, k + 1});
}

// Ear clipping (Eberly, "Triangulation by Ear Clipping"): a corner that turns left and whose
// triangle holds no reflex corner is cut off, until three remain. Corners at the same point as
// the ear's own are not tested, which is what lets a keyhole's bridge, whose two ends each
// appear twice, be clipped like any other edge.
void FaceTriangulator::ear_clip(std::size_t n) {
    prev_.resize(n);
    next_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        prev_[i] = static_cast<std::uint32_t>((i + n - 1) % n);
        next_[i] = static_cast<std::uint32_t>((i + 1) % n);
    }
    const auto turn = [&](std::uint32_t i) {
        return orient(flat_[prev_[i]], flat_[i], flat_[next_[i]]);
    };
    const auto is_ear = [&](std::uint32_t i) {
        const std::uint32_t a = prev_[i], b = next_[i];
        if (turn(i) <= 0) return false;
        const Point2D &pa = flat_[a], &pi = flat_[i], &pb = flat_[b];
        for (std::uint32_t j = next_[b]; j != a; j = next_[j]) {
            const Point2D& p = flat_[j];
            if (same(p, pa) || same(p, pi) || same(p, pb) || turn(j) > 0) continue;
            if (orient(pa, pi, p) >= 0 && orient(pi, pb, p) >= 0 && orient(pb, pa, p) >= 0) {
                return false;
            }
        }
        return true;
    };
    std::size_t remaining = n;
    const auto clip = [&](std::uint32_t i) {
        triangles_.push_back({prev_[i], i, next_[i]});
        next_[prev_[i]] = next_[i];
        prev_[next_[i]] = prev_[i];
        --remaining;
        return next_[i];
    };
    std::uint32_t i = 0;
    std::size_t misses = 0;  // corners tested in a row that were no ear
    while (remaining > 3) {
        const bool degenerate =
            same(flat_[i], flat_[prev_[i]]) || same(flat_[i], flat_[next_[i]]) || turn(i) == 0;
        if (degenerate || is_ear(i)) {
            i = clip(i);
            misses = 0;
            continue;
        }
        i = next_[i];
        if (++misses < remaining) continue;
        // No ear anywhere: the face crosses itself (or rounding says so). The first corner that
        // turns left, or failing that this one, is cut off so that the split still ends.
        std::uint32_t cut = i;
        for (std::size_t k = 0; k < remaining; ++k, cut = next_[cut]) {
            if (turn(cut) > 0) break;
        }
        if (turn(cut) <= 0) cut = i;
        i = clip(cut);
        misses = 0;
    }
    triangles_.push_back({prev_[i], i, next_[i]});
}

}  // namespace tessera::detail
