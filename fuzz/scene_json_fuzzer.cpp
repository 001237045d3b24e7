// libFuzzer target: the JSON scene reader and validator, parse_scene() (docs/scene-format.md),
// on any bytes. Every input must give a valid scene or one refusal naming its place; neither
// may crash, hang or allocate without bound.
#include <cstdint>
#include <string_view>

#include "scene_checks.h"
#include "tessera/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto scene = tessera::parse_scene(text);
    if (scene) {
        tessera::fuzz::check_accepted_scene(*scene);
    } else {
        tessera::fuzz::check_refusal(scene.error());
        // JSON text has no NFF lines to blame.
        FUZZ_CHECK(scene.error().code != tessera::ErrorCode::malformed_nff);
    }
    return 0;
}
