// Everything checked about a render request before any work starts: the query parameters
// (format, region), the body's size, the scene (JSON or NFF), and the limits. Each refusal is
// an ApiError whose message names what is wrong, and for a limit, the limit, its value and
// its flag ("image of 20000000 pixels is over the limit of 16000000 (--max-pixels)").
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api_error.h"
#include "options.h"
#include "tessera/expected.h"
#include "tessera/image_io.h"
#include "tessera/region.h"
#include "tessera/scene.h"
#include "tessera/validate.h"
#include "tessera/world.h"

namespace tessera::server {

// The query parameters of POST /v1/render and POST /v1/jobs.
struct RenderQuery {
    ImageFormat format = ImageFormat::png;
    std::optional<Region> region;  // checked against the image once the scene is known
    std::string region_text;       // as given, for messages
    std::string scene;             // scene=ID: render a kept scene (scene_cache.h); "" none
};

// Query parameters as cpp-httplib hands them over (decoded, repeated keys kept).
using QueryParams = std::multimap<std::string, std::string>;

// format=png|pfm, region=x,y,w,h and scene=ID (64 lowercase hex digits); any other parameter, or
// one given twice, is refused too, so that nothing a client writes is ignored silently.
Expected<RenderQuery, ApiError> parse_render_query(const QueryParams& params);

// The query as written in the request target (`/v1/render?format=png`): cpp-httplib drops a
// repeated identical `key=value` and empty parameters before parse_render_query sees them, so
// those are refused here, from the text.
std::optional<ApiError> check_query_text(std::string_view target);

// The codings of a body to render: cpp-httplib decodes gzip, deflate and br, and hands any
// other Content-Encoding over undecoded as if it were none, so those are refused (415); and it
// reads as chunked only the Transfer-Encoding "chunked" (else the body until the connection
// closes), so any other is refused (400).
std::optional<ApiError> check_codings(std::string_view content_encoding,
                                      std::string_view transfer_encoding);

// The body's declared size against the limit, before a byte of it is read: `content_length`
// is the header's text ("" when absent).
std::optional<ApiError> check_content_length(std::string_view content_length,
                                             std::uint64_t max_body_bytes);

// The scene in the body: NFF for Content-Type text/x-nff (or application/x-nff), JSON for
// application/json, and otherwise whichever the text looks like (docs/http-api.md).
// The scene is validated once, here: the World built from it trusts the proof. A mesh's OBJ
// text is read on up to `threads` threads (the server's --threads; 0: one per hardware thread).
// The files it names are read from `files` (a multipart body's parts, multipart_body.h),
// never from disk; a part it does not name is reported in the scene's warnings.
Expected<ValidScene, ApiError> parse_scene_body(
    std::string_view body, std::string_view content_type, int threads = 1,
    const std::map<std::string, std::string>& files = {});

// What the limits that depend on the region need of a scene, kept beside a built World so
// that a render of a kept scene is checked by the same code as one that sends the scene.
struct SceneCost {
    ImageSpec image;
    double rays_per_pixel = 1;  // tessera::worst_case_rays(scene, 1)
};
SceneCost scene_cost(const Scene& scene);

// The limits, in the order a reader meets them in the scene: pixels (the region's, else the
// image's), samples, depth, triangles; then the worst-case rays of it all (--max-rays).
std::optional<ApiError> check_limits(const Scene& scene, const RenderQuery& query,
                                     const Limits& limits);

// The limits that do not depend on the region (samples, depth, triangles): what an upload of
// a scene to keep (PUT /v1/scenes/ID) is checked against.
std::optional<ApiError> check_scene_limits(const Scene& scene, const Limits& limits);

// The limits that do (pixels, then worst-case rays), for a scene known by its cost.
std::optional<ApiError> check_region_limits(const SceneCost& cost, const RenderQuery& query,
                                            const Limits& limits);

// The region lies inside the scene's image.
std::optional<ApiError> check_region(const RenderQuery& query, const ImageSpec& image);

// A request that passed every check: the work to do.
struct RenderRequest {
    ValidScene scene;
    // Instead of `scene`: a World built before (a kept scene), with its scene's transfer curve.
    std::shared_ptr<const World> world;
    Transfer transfer = Transfer::srgb;
    RenderQuery query;
    Region region;      // the pixels to render: the query's region or the whole image
    std::string owner;  // the digest of the token that asked (tokens.h); "" without tokens
    // What reading the scene replaced or left out (the kept scene's, for a render by id): the
    // answer carries them (warnings_answer.h).
    std::vector<SceneWarning> warnings;
};

// The checks after the body is read: the scene (parsed on up to `threads` threads, with its
// `files`, as above),
// its region, then the limits.
Expected<RenderRequest, ApiError> check_render_request(
    RenderQuery query, std::string_view body, std::string_view content_type, const Limits& limits,
    int threads = 1, const std::map<std::string, std::string>& files = {});

// The checks of a render of a kept scene (no body): its region, then the limits that depend
// on it; the others were checked when it was uploaded. Its `warnings` go with the request.
Expected<RenderRequest, ApiError> check_kept_render_request(
    RenderQuery query, std::shared_ptr<const World> world, const SceneCost& cost, Transfer transfer,
    const Limits& limits, std::vector<SceneWarning> warnings = {});

}  // namespace tessera::server
