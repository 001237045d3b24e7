// libFuzzer target: the NFF reader, parse_nff() (docs/nff.md), on any bytes, and the choice
// between NFF and JSON that parse_scene_text() makes for text of unknown kind.
#include <cstdint>
#include <string_view>

#include "scene_checks.h"
#include "tessera/nff.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto scene = tessera::parse_nff(text);
    if (scene) {
        tessera::fuzz::check_accepted_scene(*scene);
    } else {
        tessera::fuzz::check_refusal(scene.error());
        // Every NFF refusal names its line, and never a JSON Pointer (docs/nff.md).
        FUZZ_CHECK(scene.error().line > 0);
        FUZZ_CHECK(scene.error().path.empty());
        FUZZ_CHECK(scene.error().code != tessera::ErrorCode::malformed_json);
    }
    // Text that looks like NFF is read as NFF, whatever its name.
    if (tessera::looks_like_nff(text)) {
        const auto chosen = tessera::parse_scene_text(text, "");
        FUZZ_CHECK(chosen.has_value() == scene.has_value());
    }
    return 0;
}
