#include "tessera/world.h"

#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <type_traits>

#include "mesh_transform.h"
#include "tessera/validate.h"
#include "world_data.h"

namespace tessera {
namespace detail {
namespace {

// Scene -> WorldData, one object at a time, then the BVH over everything bounded.
class WorldBuilder {
  public:
    explicit WorldBuilder(const Scene& scene) : scene_(scene), d_(std::make_unique<WorldData>()) {}

    std::unique_ptr<WorldData> build() {
        d_->image = scene_.image;
        d_->camera = Camera(scene_.camera, scene_.image);
        d_->settings = scene_.render;
        d_->ambient = scene_.ambient;
        d_->materials.push_back(Material{});
        for (const auto& [name, material] : scene_.materials) {
            named_[name] = static_cast<std::uint32_t>(d_->materials.size());
            d_->materials.push_back(material);
        }
        for (const Light& light : scene_.lights)
            add_light(light);
        for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
            object_ = static_cast<std::uint32_t>(i);
            std::visit([this](const auto& o) { add(o); }, scene_.objects[i]);
        }
        build_bvh();
        d_->info.triangles = d_->triangles.size();
        d_->info.triangles_dropped = dropped_;
        return std::move(d_);
    }

  private:
    std::uint32_t material(const MaterialRef& ref) {
        if (const auto* name = std::get_if<std::string>(&ref)) return named_.at(*name);
        if (const auto* inline_material = std::get_if<Material>(&ref)) {
            d_->materials.push_back(*inline_material);
            return static_cast<std::uint32_t>(d_->materials.size() - 1);
        }
        return 0;
    }

    void add_light(const Light& light) {
        LightSource s;
        if (const auto* p = std::get_if<PointLight>(&light)) {
            s.position = p->position;
            s.power = p->color * p->intensity;
        } else {
            const auto& r = std::get<RectLight>(light);
            s.area = true;
            s.position = r.corner;
            s.edge_u = r.edge_u;
            s.edge_v = r.edge_v;
            s.samples = static_cast<std::uint32_t>(r.samples);
            s.power = r.color * (r.intensity / r.samples);
        }
        d_->lights.push_back(s);
    }

    void add(const tessera::Sphere& s) {
        d_->spheres.push_back({s.center, s.radius});
        d_->sphere_material.push_back(material(s.material));
        boxes_.push_back({s.center - Vec3{s.radius, s.radius, s.radius},
                          s.center + Vec3{s.radius, s.radius, s.radius}});
        kinds_.push_back(PrimRef::make(PrimKind::sphere, d_->spheres.size() - 1));
    }

    void add(const tessera::Plane& p) {
        d_->planes.push_back({p.point, normalize(p.normal)});
        d_->plane_material.push_back(material(p.material));
    }

    void add(const tessera::Polygon& p) {
        PolygonShape shape;
        shape.normal = normalize(newell_normal(p.vertices));
        shape.point = p.vertices[0];
        projection_axes(shape.normal, shape.axis_u, shape.axis_v);
        shape.first = static_cast<std::uint32_t>(d_->polygon_vertices.size());
        shape.count = static_cast<std::uint32_t>(p.vertices.size());
        Aabb box;
        for (const Vec3& v : p.vertices) {
            d_->polygon_vertices.push_back({v[shape.axis_u], v[shape.axis_v]});
            box.extend(v);
        }
        d_->polygons.push_back(shape);
        d_->polygon_material.push_back(material(p.material));
        boxes_.push_back(box);
        kinds_.push_back(PrimRef::make(PrimKind::polygon, d_->polygons.size() - 1));
    }

    void add(const tessera::Triangle& t) {
        const std::array<Vec3, 3>* normals = t.normals ? &*t.normals : nullptr;
        add_triangle({t.vertices[0], t.vertices[1], t.vertices[2]}, normals, material(t.material));
    }

    void add(const Mesh& m) {
        const Affine affine(m.transform);
        const std::uint32_t mat = material(m.material);
        std::vector<Vec3> positions(m.positions.size());
        for (std::size_t i = 0; i < positions.size(); ++i)
            positions[i] = affine.point(m.positions[i]);
        std::vector<Vec3> normals(m.normals.size());
        for (std::size_t i = 0; i < normals.size(); ++i) {
            normals[i] = affine.normal(m.normals[i]);
        }
        const bool per_position = m.normal_indices.empty() && !m.normals.empty();
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            Index3 v = m.triangles[t];
            Index3 n =
                per_position ? v : (m.normal_indices.empty() ? Index3{} : m.normal_indices[t]);
            const bool has_normals =
                per_position || (!m.normal_indices.empty() && n[0] != Mesh::kNoNormals);
            if (affine.mirrors()) {
                std::swap(v[1], v[2]);
                std::swap(n[1], n[2]);
            }
            std::array<Vec3, 3> corner_normals;
            if (has_normals) {
                for (int k = 0; k < 3; ++k)
                    corner_normals[k] = normals[n[k]];
            }
            add_triangle({positions[v[0]], positions[v[1]], positions[v[2]]},
                         has_normals ? &corner_normals : nullptr, mat);
        }
    }

    void add_triangle(const TriangleShape& tri, const std::array<Vec3, 3>* normals,
                      std::uint32_t mat) {
        // A triangle without a normal (zero area, or an area that over- or underflows) can be
        // neither hit nor shaded: drop it, and count it for the statistics.
        const Vec3 n = cross(tri.p1 - tri.p0, tri.p2 - tri.p0);
        const double area2 = length(n);
        if (!(area2 > 0) || !std::isfinite(area2) || !is_finite(n / area2)) {
            ++dropped_;
            return;
        }
        TriangleInfo info{mat, kNoNormals, object_};
        if (normals) {
            std::array<Vec3, 3> unit;
            bool usable = true;
            for (int k = 0; k < 3; ++k) {
                const double len = length((*normals)[k]);
                usable = usable && len > 0 && std::isfinite(len);
                unit[k] = (*normals)[k] / len;
            }
            // A normal that the transform squeezed to nothing cannot shade: fall back to flat.
            if (usable) {
                info.normals = static_cast<std::uint32_t>(d_->vertex_normals.size());
                d_->vertex_normals.push_back(unit);
            }
        }
        d_->triangles.push_back(tri);
        d_->triangle_info.push_back(info);
        Aabb box;
        box.extend(tri.p0);
        box.extend(tri.p1);
        box.extend(tri.p2);
        boxes_.push_back(box);
        kinds_.push_back(PrimRef::make(PrimKind::triangle, d_->triangles.size() - 1));
    }

    // Builds the BVH, then stores every primitive array in the order the leaves name them, so
    // that the primitives of a leaf lie next to each other in memory.
    void build_bvh() {
        d_->bvh = Bvh::build(boxes_);
        boxes_ = {};
        const std::vector<std::uint32_t>& order = d_->bvh.order();
        WorldData& d = *d_;
        std::vector<TriangleShape> triangles;
        std::vector<TriangleInfo> triangle_info;
        std::vector<SphereShape> spheres;
        std::vector<std::uint32_t> sphere_material;
        std::vector<PolygonShape> polygons;
        std::vector<std::uint32_t> polygon_material;
        triangles.reserve(d.triangles.size());
        triangle_info.reserve(d.triangles.size());
        d.items.reserve(order.size());
        for (std::uint32_t item : order) {
            const PrimRef ref = kinds_[item];
            const std::uint32_t i = ref.index();
            switch (ref.kind()) {
                case PrimKind::triangle:
                    d.items.push_back(PrimRef::make(ref.kind(), triangles.size()));
                    triangles.push_back(d.triangles[i]);
                    triangle_info.push_back(d.triangle_info[i]);
                    break;
                case PrimKind::sphere:
                    d.items.push_back(PrimRef::make(ref.kind(), spheres.size()));
                    spheres.push_back(d.spheres[i]);
                    sphere_material.push_back(d.sphere_material[i]);
                    break;
                case PrimKind::polygon:
                    d.items.push_back(PrimRef::make(ref.kind(), polygons.size()));
                    polygons.push_back(d.polygons[i]);
                    polygon_material.push_back(d.polygon_material[i]);
                    break;
                case PrimKind::plane:  // never in the BVH
                    break;
            }
        }
        d.triangles = std::move(triangles);
        d.triangle_info = std::move(triangle_info);
        d.spheres = std::move(spheres);
        d.sphere_material = std::move(sphere_material);
        d.polygons = std::move(polygons);
        d.polygon_material = std::move(polygon_material);
        kinds_ = {};
        d.info.primitives = d.items.size();
        d.info.bvh_nodes = d.bvh.nodes().size();
        d.info.bvh_bytes =
            d.bvh.nodes().size() * sizeof(BvhNode) + d.items.size() * sizeof(PrimRef);
    }

    const Scene& scene_;
    std::unique_ptr<WorldData> d_;
    std::map<std::string, std::uint32_t> named_;
    std::vector<Aabb> boxes_;     // per primitive, in the order added
    std::vector<PrimRef> kinds_;  // per primitive, in the order added
    std::uint32_t object_ = 0;
    std::uint64_t dropped_ = 0;
};

}  // namespace
}  // namespace detail

World::World(const Scene& scene) {
    const auto start = std::chrono::steady_clock::now();
    if (auto error = validate(scene)) throw SceneException(std::move(*error));
    auto data = detail::WorldBuilder(scene).build();
    data->info.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    data_ = std::move(data);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldInfo& World::info() const {
    return data_->info;
}
const ImageSpec& World::image() const {
    return data_->image;
}

}  // namespace tessera
