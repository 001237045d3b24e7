// Wavefront OBJ text (the `obj` form of a mesh) into mesh arrays.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera::detail {

struct ObjError {
    int line = 0;  // 1-based line of the OBJ text
    std::string message;
};

// Reads `v`, `vn` and `f` statements (corners as v, v/vt, v//vn or v/vt/vn; negative indices
// count back from the latest vertex); faces of more than three corners are split into a fan of
// triangles; every other statement is ignored. Fills positions, triangles, normals and
// normal_indices (kNoNormals for a triangle whose corners carry no normals) and sets from_obj.
Expected<Mesh, ObjError> read_obj(std::string_view text);

// Below this much text, threads would cost more than they save.
inline constexpr std::size_t kObjParallelBytes = std::size_t{1} << 20;

// The same on up to `threads` threads (0: one per hardware thread), a text of at least
// `parallel_bytes` read in chunks of whole lines at once; the mesh and any error are exactly
// those of read_obj(text).
Expected<Mesh, ObjError> read_obj(std::string_view text, int threads,
                                  std::size_t parallel_bytes = kObjParallelBytes);

}  // namespace tessera::detail
