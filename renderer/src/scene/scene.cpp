#include "tessera/scene.h"

#include <type_traits>

namespace tessera {

std::uint64_t triangle_count(const Scene& scene) {
    std::uint64_t count = 0;
    for (const Object& object : scene.objects) {
        count += std::visit(
            [](const auto& o) -> std::uint64_t {
                using T = std::decay_t<decltype(o)>;
                if constexpr (std::is_same_v<T, Mesh>) {
                    return o.triangles.size();
                } else if constexpr (std::is_same_v<T, Triangle>) {
                    return 1;
                } else if constexpr (std::is_same_v<T, Polygon>) {
                    // Guarded, since a scene may be counted before it is validated.
                    return o.vertices.size() >= 2 ? o.vertices.size() - 2 : 0;
                } else {
                    return 0;
                }
            },
            object);
    }
    return count;
}

}  // namespace tessera
