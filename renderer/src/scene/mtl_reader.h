// Wavefront MTL text (the files an OBJ names by mtllib) into Tessera materials
// (docs/scene-format.md, "Materials from MTL" says how each statement maps).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/expected.h"
#include "tessera/scene.h"

namespace tessera::detail {

struct MtlError {
    int line = 0;  // 1-based line of the MTL text
    std::string message;
};

struct MtlMaterial {
    std::string name;
    Material material;   // its texture still empty: map_kd is relative to the MTL's folder
    std::string map_kd;  // the map_Kd file as written, options left out; "" for none
};

struct MtlLibrary {
    std::vector<MtlMaterial> materials;  // in the file's order; a name given twice: the last
    // Statements read but not used (Ka, map_Bump, Tf, a map_Kd option, ...; unknown ones),
    // each keyword with its count: reported as one warning per file.
    std::map<std::string, int> ignored;
    // Values changed on their way in ("line 9: d 1 and Tr 0.5 disagree, d wins"): warnings.
    std::vector<std::string> notes;
};

// Reads newmtl, Kd, Ks, Ns, d, Tr, Ni, illum and map_Kd; errors name the line.
Expected<MtlLibrary, MtlError> read_mtl(std::string_view text);

}  // namespace tessera::detail
