// A scene's warnings (tessera/scene.h, SceneWarning) as the answers carry them
// (docs/http-api.md "Warnings"): the header of an image answer, and the "warnings" array of
// the JSON answers. Both are bounded, and say how many were left out, so that a scene with
// thousands of warnings neither blows up an answer nor loses one silently.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/scene.h"

namespace tessera::server {

inline constexpr std::string_view kWarningsHeader = "X-Tessera-Warnings";
// The header's value at most, in bytes: far inside any proxy's header limit.
inline constexpr std::size_t kMaxWarningsHeaderBytes = 2048;
// The JSON lists this many warnings at most, in this many bytes of JSON text at most (the
// first always), each path and message cut to kMaxWarningBytes: a scene's answer stays well
// inside the 64 KiB a client takes of it (tessera/client/tile_answer.h).
inline constexpr std::size_t kMaxWarningsListed = 100;
inline constexpr std::size_t kMaxWarningsJsonBytes = 16 << 10;
inline constexpr std::size_t kMaxWarningBytes = 1024;

// "2 warnings: /objects/0: line 7: 1 normal (vn) of zero length... | part "a.txt" ..." with,
// past the bound, " (and 3 more)"; empty for none. Header-safe: bytes outside printable
// ASCII, '%' and '|' are percent-encoded (%0A, %C3%A9, %25, %7C), so that " | " only ever
// separates two (a message's own "; " is left readable).
std::string warnings_header(const std::vector<SceneWarning>& warnings);

// [{"path", "message"}, ...]: the first of them, within the bounds above.
nlohmann::json warnings_json(const std::vector<SceneWarning>& warnings);

// Adds "warnings" (always, [] for none) to a JSON answer, and "warnings_more" (how many
// were left out of the list) when the bounds left some out.
void add_warnings(nlohmann::json& answer, const std::vector<SceneWarning>& warnings);

}  // namespace tessera::server
