#include "tessera/error.h"

namespace tessera {

const char* code_name(ErrorCode code) {
    switch (code) {
        case ErrorCode::malformed_json:
            return "malformed_json";
        case ErrorCode::invalid_scene:
            return "invalid_scene";
        case ErrorCode::malformed_nff:
            return "malformed_nff";
    }
    return "invalid_scene";  // unreachable for a valid enumerator
}

}  // namespace tessera
