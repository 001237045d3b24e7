#include "tessera/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <type_traits>

#include "core/unit_vector.h"
#include "scene/mesh_transform.h"
#include "tessera/validate.h"
#include "world/bundle_cull.h"
#include "world/world_data.h"

namespace tessera {
namespace detail {
namespace {

// Scene -> WorldData, one object at a time, then the BVH over everything bounded.
// Capacity for `extra` more elements, and at least double the current one when it grows, so
// that many small meshes one after another still cost linear time.
template <class Vector>
void reserve_more(Vector& v, std::size_t extra) {
    if (v.capacity() - v.size() < extra) v.reserve(std::max(v.size() + extra, 2 * v.capacity()));
}

class WorldBuilder {
  public:
    WorldBuilder(const Scene& scene, unsigned threads)
        : scene_(scene), threads_(threads), d_(std::make_unique<WorldData>()) {}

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
        add_textures();
        build_bvh();
        std::size_t buffered = 0;
        for (const LightSource& light : d_->lights) {
            const bool buffer = !light.area && buffered < LightBuffer::kMaxLights;
            buffered += buffer;
            d_->light_buffers.push_back(buffer ? LightBuffer(light.position, d_->item_bounds)
                                               : LightBuffer());
        }
        d_->info.triangles_dropped = dropped_;
        d_->info.normals_replaced = normals_replaced_;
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

    // The scene's textures, and per material which it is (validate() has checked the names).
    void add_textures() {
        if (scene_.textures.empty()) return;
        std::map<std::string, std::uint32_t> index;
        for (const auto& [path, texture] : scene_.textures) {
            index[path] = static_cast<std::uint32_t>(d_->textures.size());
            d_->textures.emplace_back(texture);
        }
        d_->material_texture.reserve(d_->materials.size());
        for (const Material& m : d_->materials)
            d_->material_texture.push_back(m.texture.empty() ? kNoTexture : index.at(m.texture));
    }

    bool textured(const MaterialRef& ref) const {
        if (const auto* name = std::get_if<std::string>(&ref)) {
            return !scene_.materials.at(*name).texture.empty();
        }
        const auto* m = std::get_if<Material>(&ref);
        return m && !m->texture.empty();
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
            if (r.adaptive) s.probe_side = (1u << *r.adaptive) + 1;
        }
        d_->lights.push_back(s);
    }

    void add(const tessera::Sphere& s) {
        d_->spheres.push_back({s.center, s.radius});
        d_->sphere_material.push_back(material(s.material));
        add_item({s.center - Vec3{s.radius, s.radius, s.radius},
                  s.center + Vec3{s.radius, s.radius, s.radius}},
                 PrimRef::make(PrimKind::sphere, d_->spheres.size() - 1));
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
        add_item(box, PrimRef::make(PrimKind::polygon, d_->polygons.size() - 1));
    }

    void add(const tessera::Triangle& t) {
        const auto first = static_cast<std::uint32_t>(vertices_.size());
        vertices_.insert(vertices_.end(), t.vertices.begin(), t.vertices.end());
        std::array<std::uint32_t, 3> normals;
        bool smooth = t.normals.has_value();
        for (int k = 0; k < 3 && smooth; ++k) {
            normals[k] = static_cast<std::uint32_t>(d_->unit_normals.size());
            smooth = add_unit_normal((*t.normals)[k]);
        }
        normals_replaced_ += t.normals.has_value() && !smooth;
        add_triangle({first, first + 1, first + 2}, smooth ? &normals : nullptr,
                     material(t.material));
    }

    void add(const Mesh& m) {
        const Affine affine(m.transform);
        const std::uint32_t mat = material(m.material);
        // The OBJ's own materials (usemtl), unless the scene gives the mesh one.
        std::vector<std::uint32_t> own;
        const bool per_triangle = std::holds_alternative<std::monostate>(m.material) &&
                                  !m.materials.empty() && !m.triangle_materials.empty();
        bool any_texture = textured(m.material);
        if (per_triangle) {
            for (const Material& material : m.materials) {
                own.push_back(static_cast<std::uint32_t>(d_->materials.size()));
                d_->materials.push_back(material);
                any_texture = any_texture || !material.texture.empty();
            }
        }
        // Texture coordinates are kept only where a texture can use them.
        const bool with_uvs = any_texture && !m.uv_indices.empty();
        const auto uv_base = static_cast<std::uint32_t>(d_->uvs.size());
        if (with_uvs) d_->uvs.insert(d_->uvs.end(), m.uvs.begin(), m.uvs.end());
        // The mesh's vertices join the pool once; its triangles name them.
        const auto base = static_cast<std::uint32_t>(vertices_.size());
        reserve_more(vertices_, m.positions.size());
        for (const Vec3& p : m.positions)
            vertices_.push_back(affine.point(p));
        // Its normals likewise, each made unit once; `usable` marks those that can be.
        const auto normal_base = static_cast<std::uint32_t>(d_->unit_normals.size());
        reserve_more(d_->unit_normals, m.normals.size());
        std::vector<bool> usable(m.normals.size());
        for (std::size_t i = 0; i < m.normals.size(); ++i)
            usable[i] = add_unit_normal(affine.normal(m.normals[i]));
        const bool per_position = m.normal_indices.empty() && !m.normals.empty();
        // Room for the mesh's triangles at once: growing by doubling would copy each one
        // twice on average (hundreds of megabytes for millions of triangles).
        reserve_more(triangles_, m.triangles.size());
        reserve_more(items_, m.triangles.size());
        reserve_more(kinds_, m.triangles.size());
        if (!m.normals.empty()) reserve_more(d_->normal_corners, m.triangles.size());
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            Index3 v = m.triangles[t];
            Index3 n =
                per_position ? v : (m.normal_indices.empty() ? Index3{} : m.normal_indices[t]);
            const bool has_normals =
                per_position || (!m.normal_indices.empty() && n[0] != Mesh::kNoNormals);
            Index3 uv{};
            const bool has_uvs = with_uvs && m.uv_indices[t][0] != Mesh::kNoNormals;
            if (has_uvs) {
                uv = {uv_base + m.uv_indices[t][0], uv_base + m.uv_indices[t][1],
                      uv_base + m.uv_indices[t][2]};
            }
            if (affine.mirrors()) {
                std::swap(v[1], v[2]);
                std::swap(n[1], n[2]);
                std::swap(uv[1], uv[2]);
            }
            std::uint32_t triangle_mat = mat;
            if (per_triangle && m.triangle_materials[t] != Mesh::kNoMaterial) {
                triangle_mat = own[m.triangle_materials[t]];
            }
            // A normal that the transform squeezed to nothing cannot shade: flat instead.
            const bool smooth = has_normals && usable[n[0]] && usable[n[1]] && usable[n[2]];
            normals_replaced_ += has_normals && !smooth;
            const std::array<std::uint32_t, 3> corner_normals{
                normal_base + n[0], normal_base + n[1], normal_base + n[2]};
            add_triangle({base + v[0], base + v[1], base + v[2]},
                         smooth ? &corner_normals : nullptr, triangle_mat, has_uvs ? &uv : nullptr);
        }
    }

    void add_item(const Aabb& box, PrimRef ref) {
        const auto id = static_cast<std::uint32_t>(kinds_.size());
        items_.emplace_back(box, id, ref.kind() == PrimKind::triangle);
        if (id < kCullMaxItems) small_boxes_.push_back(box);
        kinds_.push_back(ref);
    }

    // `n` made unit, appended to the world's unit normals; false where it cannot be (zero,
    // or too large for its length), and then what was appended is no normal to shade by.
    bool add_unit_normal(const Vec3& n) {
        const double len = length(n);
        d_->unit_normals.push_back(n / len);
        return len > 0 && std::isfinite(len);
    }

    // The triangle of pool vertices `corners`, smooth with the unit normals `normals` at its
    // corners, or flat for none.
    void add_triangle(const std::array<std::uint32_t, 3>& corners,
                      const std::array<std::uint32_t, 3>* normals, std::uint32_t mat,
                      const std::array<std::uint32_t, 3>* uvs = nullptr) {
        // The corners read in place, not copied: copies of 24-byte vectors read back in
        // 16-byte halves stalled the store buffer, once per triangle.
        const Vec3& p0 = vertices_[corners[0]];
        const Vec3& p1 = vertices_[corners[1]];
        const Vec3& p2 = vertices_[corners[2]];
        // A triangle without a normal (zero area, or a cross product of its edges that over-
        // or underflows) can be neither hit nor shaded: drop it, and count it for the
        // statistics. The normal is found by unit_vector(), not normalize(): the square of a
        // cross product of 1e160 would overflow, and drop every triangle larger than 1e77.
        const Vec3 n = cross(p1 - p0, p2 - p0);
        const double largest = max_component(abs(n));
        // Inside (2^-500, 2^500) the length neither overflows nor underflows, so the unit
        // vector is finite and need not be made (a square root and divisions per triangle).
        const bool in_range = largest > 0x1p-500 && largest < 0x1p500;
        if (!in_range &&
            (!(largest > 0) || !std::isfinite(largest) || !is_finite(unit_vector(n)))) {
            ++dropped_;
            return;
        }
        std::uint32_t normal_index = kNoNormals;
        if (normals) {
            normal_index = static_cast<std::uint32_t>(d_->normal_corners.size());
            d_->normal_corners.push_back(*normals);
        }
        Aabb box;
        box.extend(p0);
        box.extend(p1);
        box.extend(p2);
        if (object_bounds_.size() <= object_) object_bounds_.resize(object_ + 1);
        object_bounds_[object_].extend(box);
        // Texture coordinates, per triangle from the first that has any on.
        if (uvs || !pending_uvs_.empty()) {
            pending_uvs_.resize(triangles_.size(), {kNoUvs, kNoUvs, kNoUvs});
            pending_uvs_.push_back(uvs ? *uvs : std::array{kNoUvs, kNoUvs, kNoUvs});
        }
        PendingTriangle& t = triangles_.emplace_back();
        t.corners = corners;
        t.info = {mat, normal_index, object_, 0};
        add_item(box, PrimRef::make(PrimKind::triangle, triangles_.size() - 1));
    }

    // Builds the binary SAH tree over every bounded primitive, then its 4-wide form. Each
    // binary leaf becomes a range of items: its triangles packed by object into blocks of
    // four (relative to the object's anchor), its spheres and polygons one item each, every
    // array stored in the order the leaves name it, so that a leaf's data lie together.
    void build_bvh() {
        WorldData& d = *d_;
        std::vector<std::uint32_t> anchor_of(object_bounds_.size(), kNoAnchor);
        // Per object: its anchor, the power of two its blocks are in units of, and its reach
        // (half its box's diagonal, rounded up: no vertex lies farther from the anchor).
        std::vector<float> reach_of(object_bounds_.size(), 0.0f);
        std::vector<int> exponent_of(object_bounds_.size(), 0);
        for (std::size_t o = 0; o < object_bounds_.size(); ++o) {
            if (object_bounds_[o].empty()) continue;
            anchor_of[o] = static_cast<std::uint32_t>(d.anchors.size());
            d.anchors.push_back(object_bounds_[o].centroid());
            const Vec3 half = object_bounds_[o].diagonal() * 0.5;
            const double largest = max_component(half);  // > 0: a kept triangle has an area
            const double reach = length(half / largest) * largest;  // no overflow, no underflow
            std::frexp(reach, &exponent_of[o]);                     // reach < 2^exponent
            reach_of[o] = float_up(next_up(std::ldexp(reach, -exponent_of[o])));
        }
        const Bvh bvh2 = Bvh::build(std::move(items_), threads_);
        // A small world keeps its items' boxes for the bundle culls and the light buffers
        // (there are at most as many items as primitives).
        const bool keep_bounds = kinds_.size() <= kCullMaxItems;
        std::vector<SphereShape> spheres;
        std::vector<std::uint32_t> sphere_material;
        std::vector<PolygonShape> polygons;
        std::vector<std::uint32_t> polygon_material;
        d.triangle_info.reserve(triangles_.size());
        if (!pending_uvs_.empty()) d.triangle_uvs.reserve(triangles_.size());
        d.triangle_blocks.reserve(triangles_.size() / 3);
        const auto& order = bvh2.order();
        std::vector<std::uint32_t> leaf_triangles;  // one leaf's, the buffer reused
        auto emit_leaf = [&](std::uint32_t first, std::uint32_t count) {
            const auto start = static_cast<std::uint32_t>(d.items.size());
            leaf_triangles.clear();
            for (std::uint32_t k = first; k < first + count; ++k) {
                const PrimRef ref = kinds_[order[k]];
                const std::uint32_t i = ref.index();
                if (ref.kind() == PrimKind::triangle) {
                    leaf_triangles.push_back(i);
                } else if (ref.kind() == PrimKind::sphere) {
                    if (keep_bounds) {
                        d.sphere_item.push_back(static_cast<std::uint32_t>(d.items.size()));
                        d.item_bounds.push_back(small_boxes_[order[k]]);
                    }
                    d.items.push_back(PrimRef::make(PrimKind::sphere, spheres.size()));
                    spheres.push_back(d.spheres[i]);
                    sphere_material.push_back(d.sphere_material[i]);
                } else if (ref.kind() == PrimKind::polygon) {
                    if (keep_bounds) d.item_bounds.push_back(small_boxes_[order[k]]);
                    d.items.push_back(PrimRef::make(PrimKind::polygon, polygons.size()));
                    polygons.push_back(d.polygons[i]);
                    polygon_material.push_back(d.polygon_material[i]);
                }
            }
            // Blocks hold the triangles of one object only: one anchor for all four lanes.
            // A leaf of one object (most leaves) is already in that order.
            const auto by_object = [&](std::uint32_t a, std::uint32_t b) {
                return triangles_[a].info.object < triangles_[b].info.object;
            };
            if (!std::is_sorted(leaf_triangles.begin(), leaf_triangles.end(), by_object))
                std::stable_sort(leaf_triangles.begin(), leaf_triangles.end(), by_object);
            for (std::size_t k = 0; k < leaf_triangles.size();) {
                const std::uint32_t object = triangles_[leaf_triangles[k]].info.object;
                Triangle4 block{};
                block.anchor = anchor_of[object];
                block.reach = reach_of[object];
                block.exponent = exponent_of[object];
                const Vec3 anchor = d.anchors[block.anchor];
                const double inv_unit = block_unit(-block.exponent);  // exact scaling
                const auto index = static_cast<std::uint32_t>(d.triangle_blocks.size());
                int lane = 0;
                for (; lane < 4 && k < leaf_triangles.size() &&
                       triangles_[leaf_triangles[k]].info.object == object;
                     ++lane, ++k) {
                    PendingTriangle& t = triangles_[leaf_triangles[k]];
                    for (int v = 0; v < 3; ++v) {
                        for (int a = 0; a < 3; ++a) {
                            block.v[v][a][lane] = static_cast<float>(
                                (vertices_[t.corners[v]][a] - anchor[a]) * inv_unit);
                        }
                    }
                    t.info.slot = 4 * index + static_cast<std::uint32_t>(lane);
                    block.triangle[lane] = static_cast<std::uint32_t>(d.triangle_info.size());
                    d.triangle_info.push_back(t.info);
                    if (!pending_uvs_.empty()) {
                        const std::uint32_t p = leaf_triangles[k];
                        d.triangle_uvs.push_back(p < pending_uvs_.size()
                                                     ? pending_uvs_[p]
                                                     : std::array{kNoUvs, kNoUvs, kNoUvs});
                    }
                }
                for (; lane < 4; ++lane)
                    block.triangle[lane] = kNoTriangle;
                if (keep_bounds) d.item_bounds.push_back(block_bounds(block, anchor));
                d.triangle_blocks.push_back(block);
                d.items.push_back(PrimRef::make(PrimKind::triangle, index));
            }
            return Bvh4::ItemRange{start, static_cast<std::uint32_t>(d.items.size()) - start};
        };
        d.bvh = Bvh4::collapse(bvh2, emit_leaf);
        d.item_neighbours = item_neighbourhoods(d.item_bounds);
        d.spheres = std::move(spheres);
        d.sphere_material = std::move(sphere_material);
        d.polygons = std::move(polygons);
        d.polygon_material = std::move(polygon_material);
        d.info.triangles = triangles_.size();
        triangles_ = {};
        pending_uvs_ = {};
        vertices_ = {};
        kinds_ = {};
        d.info.primitives = d.items.size();
        d.info.bvh_nodes = d.bvh.nodes().size();
        d.info.bvh_bytes = d.bvh.nodes().size() * sizeof(Bvh4Node) +
                           d.items.size() * sizeof(PrimRef) +
                           d.triangle_blocks.size() * sizeof(Triangle4);
    }

    // The box of a block's triangles as its test sees them (the float vertices), grown by
    // the test's own error: the local origin and the shear rounded to float, relative to
    // the anchor and the object's reach (a 16th of a float digit's worth to spare).
    static Aabb block_bounds(const Triangle4& block, const Vec3& anchor) {
        const double unit = block_unit(block.exponent);
        Aabb box;
        for (int lane = 0; lane < 4 && block.triangle[lane] != kNoTriangle; ++lane) {
            for (int v = 0; v < 3; ++v) {
                box.extend(anchor +
                           Vec3{block.v[v][0][lane], block.v[v][1][lane], block.v[v][2][lane]} *
                               unit);
            }
        }
        const double grow = 0x1p-20 * (max_component(abs(anchor)) + block.reach * unit);
        box.lo = box.lo - Vec3{grow, grow, grow};
        box.hi = box.hi + Vec3{grow, grow, grow};
        return box;
    }

    // A triangle as the scene gives it, until the BVH says which block it goes into: its
    // corners in the vertex pool (a mesh's shared vertices once, not once per triangle).
    struct PendingTriangle {
        std::array<std::uint32_t, 3> corners;
        TriangleInfo info;
    };
    static constexpr std::uint32_t kNoAnchor = 0xffffffffu;

    const Scene& scene_;
    unsigned threads_;  // for the BVH build (0: its own default)
    std::unique_ptr<WorldData> d_;
    std::map<std::string, std::uint32_t> named_;
    LargeVector<PendingTriangle> triangles_;
    std::vector<std::array<std::uint32_t, 3>> pending_uvs_;  // per triangles_, where any has
    LargeVector<Vec3> vertices_;       // the triangles' corners, in world coordinates
    std::vector<Aabb> object_bounds_;  // per object: the box of its triangles
    // Per primitive, in the order added: its box for the BVH (grouped: a triangle), and on a
    // world small enough to keep its items' boxes (kCullMaxItems) the double box too.
    LargeVector<BvhItem> items_;
    std::vector<Aabb> small_boxes_;
    LargeVector<PrimRef> kinds_;  // per primitive, in the order added
    std::uint32_t object_ = 0;
    std::uint64_t dropped_ = 0;
    std::uint64_t normals_replaced_ = 0;  // triangles shaded flat for a normal unusable
};

}  // namespace
}  // namespace detail

// Validation runs once on the way to a World: here for a plain Scene, which anyone may have
// built or edited, and in the parser for a ValidScene, whose scene cannot change after.
namespace {

template <class T, class A>
std::uint64_t held_bytes(const std::vector<T, A>& v) {
    if constexpr (std::is_same_v<A, detail::LargeAllocator<T>>) {
        if (v.capacity() * sizeof(T) >= A::kMappedBytes) return A::mapped_size(v.capacity());
    }
    return v.capacity() * sizeof(T);
}

// WorldInfo::bytes: each array as allocated, not as filled.
std::uint64_t world_bytes(const detail::WorldData& d) {
    std::uint64_t bytes =
        sizeof(d) + held_bytes(d.materials) + held_bytes(d.lights) + held_bytes(d.triangle_blocks) +
        held_bytes(d.anchors) + held_bytes(d.triangle_info) + held_bytes(d.unit_normals) +
        held_bytes(d.normal_corners) + held_bytes(d.spheres) + held_bytes(d.sphere_material) +
        held_bytes(d.polygons) + held_bytes(d.polygon_material) + held_bytes(d.polygon_vertices) +
        held_bytes(d.planes) + held_bytes(d.plane_material) + held_bytes(d.bvh.nodes()) +
        held_bytes(d.items) + held_bytes(d.item_bounds) + held_bytes(d.light_buffers) +
        held_bytes(d.item_neighbours) + held_bytes(d.sphere_item) + held_bytes(d.textures) +
        held_bytes(d.material_texture) + held_bytes(d.uvs) + held_bytes(d.triangle_uvs);
    for (const auto& texture : d.textures)
        bytes += held_bytes(texture.linear);
    for (const auto& buffer : d.light_buffers)
        bytes += buffer.heap_bytes();
    return bytes;
}

}  // namespace

World::World(const Scene& scene, int threads) {
    if (auto error = validate(scene)) throw SceneException(std::move(*error));
    build(scene, threads);
}

World::World(const ValidScene& scene, int threads) {
    build(scene.scene(), threads);
}

void World::build(const Scene& scene, int threads) {
    const auto start = std::chrono::steady_clock::now();
    auto data = detail::WorldBuilder(scene, static_cast<unsigned>(std::max(0, threads))).build();
    data->info.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    data->info.bytes = world_bytes(*data);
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
