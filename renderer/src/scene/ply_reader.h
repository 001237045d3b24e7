// PLY (Stanford polygon file format), ASCII and binary of either byte order, into mesh arrays.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera::detail {

struct PlyError {
    // Where the problem is: a 1-based line of the header or of ASCII data; in binary data
    // line is 0 and `offset` is the byte offset from the start of the file (-1 otherwise).
    int line = 0;
    std::int64_t offset = -1;
    std::string message;  // place first: "line 12: face 3: ..." or "byte 1043: face 7: ..."
};

// Reads the `vertex` element's x y z (any numeric type), nx ny nz where all three are
// given, and a texture coordinate pair (s t, u v, texture_u texture_v or texture_s
// texture_t); the `face` element's vertex_indices (or vertex_index) list, of any integer
// count and index types. Faces of more than three corners are split on their own plane
// (face_triangulation.h). What cannot be used is repaired and reported in `warnings`
// (nothing silently): other properties and elements are skipped, faces of fewer than three
// corners dropped, a normal of zero length or not finite (or a texture coordinate not finite)
// left off the triangles that use it, which then shade flat (untextured). Refused with the
// place named: a header that is not PLY, data that ends early or does not read as its type,
// an index out of range, a coordinate that is not finite.
Expected<Mesh, PlyError> read_ply(std::string_view bytes, std::vector<SceneWarning>& warnings);

}  // namespace tessera::detail
