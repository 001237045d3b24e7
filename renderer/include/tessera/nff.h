// Reading NFF (Neutral File Format), the text format of Eric Haines' Standard Procedural
// Databases, into the scene model (docs/nff.md); and the SPD test procedure under which the
// published ray counts of those scenes were measured.
#pragma once

#include <string_view>

#include "tessera/error.h"
#include "tessera/expected.h"
#include "tessera/scene.h"
#include "tessera/scene_files.h"
#include "tessera/validate.h"

namespace tessera {

// Whether `text` reads as NFF rather than JSON: its first word (after any whitespace) is an
// NFF entity (v, b, l, f, c, s, p, pp) or starts a `#` comment. JSON starts with `{`.
bool looks_like_nff(std::string_view text);

// Parses and validates an NFF scene, as parse_scene() does a JSON one. Every error names the
// NFF line and entity ("line 7 (s): radius must be greater than 0") and sets `line`; `path`
// is empty, since there is no JSON to point into. Unreadable text is malformed_nff; a
// readable file whose scene breaks a rule of the scene format is invalid_scene. The
// ValidScene is the proof that a World trusts (parse_nff hands out the plain Scene).
Expected<ValidScene, SceneError> parse_valid_nff(std::string_view text);
Expected<Scene, SceneError> parse_nff(std::string_view text);

// The one entry point for scene text of either kind: NFF when `name` (a file name, or
// anything else that names the text) ends in ".nff" in any case or the text looks like NFF,
// else JSON through parse_scene() on up to `threads` threads, its files from `files` (as
// there; NFF names no files).
Expected<ValidScene, SceneError> parse_valid_scene_text(std::string_view text,
                                                        std::string_view name, int threads = 0,
                                                        const SceneFiles& files = {});
Expected<Scene, SceneError> parse_scene_text(std::string_view text, std::string_view name,
                                             int threads = 0, const SceneFiles& files = {});

// The scene set up for the SPD test procedure, for comparing ray counts with published ones:
// one more pixel each way with the field of view widened by half a pixel on every side, so
// that the new pixel centres lie where the old pixel corners were (512 x 512 becomes 513 x 513
// eye rays through the corners); SPD depth 5 (max_depth 4: SPD counts the eye ray as level 1),
// no weight cut-off, one sample, no adaptive sampling, and spd_rays (the SPD's rule 8: a
// reflected ray at every hit on a transparent surface). Works for any valid scene, JSON or NFF.
Scene spd_procedure(Scene scene);

}  // namespace tessera
