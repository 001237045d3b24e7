// Wavefront OBJ text (the `obj` form of a mesh) into mesh arrays.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera::detail {

struct ObjError {
    int line = 0;  // 1-based line of the OBJ text
    std::string message;
};

// Something the read replaced or left out, the file still read (docs/scene-format.md, "OBJ").
struct ObjWarning {
    int line = 0;  // 1-based line of the first case, 0 for the text as a whole
    std::string message;
};

// The warning as a sentence: "line 1560: ..." (the message alone for line 0).
std::string obj_warning_text(const ObjWarning& warning);

// Reads `v`, `vn`, `vt` and `f` statements (corners as v, v/vt, v//vn or v/vt/vn; negative
// indices count back from the latest one), and records `mtllib` and `usemtl`; `o`, `g` and `s`
// are accepted and change nothing. A face of more than three corners is split on its own plane
// (face_triangulation.h). A normal of zero length or not finite is kept as zero, so that the
// World shades the triangles naming it flat; other statements are skipped. What was replaced
// or skipped goes to `warnings` (when given), each once with its count and first line.
Expected<Mesh, ObjError> read_obj(std::string_view text,
                                  std::vector<ObjWarning>* warnings = nullptr);

// Below this much text, threads would cost more than they save.
inline constexpr std::size_t kObjParallelBytes = std::size_t{1} << 20;

// The same on up to `threads` threads (0: one per hardware thread), a text of at least
// `parallel_bytes` read in chunks of whole lines at once; the mesh and any error are exactly
// those of read_obj(text), and so are the warnings.
Expected<Mesh, ObjError> read_obj(std::string_view text, int threads,
                                  std::size_t parallel_bytes = kObjParallelBytes,
                                  std::vector<ObjWarning>* warnings = nullptr);

}  // namespace tessera::detail
