// Rendering one image over many tessera-server instances (or one load balancer in front of
// them): the scene is uploaded once to each server that lacks it (by its SHA-256, scene_id.h),
// then the image is cut into tiles sent by that id, up to `parallel` of them in flight at once
// over the servers; a tile that fails or times out is retried on another server; the tiles are
// stitched into the very bytes a one-piece local render gives. docs/distributed.md.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/client/scene_id.h"
#include "tessera/expected.h"
#include "tessera/image_io.h"
#include "tessera/region.h"
#include "tessera/scene.h"

namespace tessera::client {

struct DistributedProgress {
    int tiles_done = 0, tiles_total = 0;
    std::uint64_t rays = 0;
    double seconds = 0;
};

struct DistributedOptions {
    std::vector<std::string> servers;  // base URLs, http://host:port
    int tile_size = 0;                 // 0: chosen from the slots and the scene's cost (tiling.h)
    int parallel = 0;                  // requests in flight in all; 0: two per server
    int retries = 3;  // further attempts for a failed tile, on another server where possible
    // The whole of one tile's request (connecting, sending, the server's render, the answer),
    // however slowly the bytes come: past it the request is dropped and the tile retried.
    int timeout_s = 600;
    // Sent as "Authorization: Bearer TOKEN" on every request when not empty; never printed.
    std::string token;
    ImageFormat format = ImageFormat::png;  // of the result, and of the tiles on the wire
    std::optional<Region> region;           // default: the whole image
    // Called once the servers have said the image's size, before any tile: the region to
    // render (nothing: the whole image), or why there is none (the render fails with it, and
    // `usage` set). Without it, `region` is used, checked to fit.
    std::function<Expected<std::optional<Region>, std::string>(int width, int height)>
        choose_region;
    // Stitch tiles from servers that report different versions or builds.
    bool allow_mixed_builds = false;
    std::function<void(const DistributedProgress&)> on_progress;  // never two calls at once
    const std::atomic<bool>* cancel = nullptr;
};

struct ServerReport {
    std::string url;
    int tiles = 0;     // rendered there
    int failures = 0;  // attempts that failed there
    int uploads = 0;   // PUTs of the scene
    // What was sent there: the scene's uploads, and the tile requests (request line, headers
    // and any body), in bytes.
    std::uint64_t upload_bytes = 0, request_bytes = 0;
    double build_s = 0;          // the World builds the uploads cost there (its build_ms)
    std::string version, build;  // of its first answer
};

struct DistributedResult {
    std::vector<std::uint8_t> image;  // the encoded file
    std::string scene_id;
    int width = 0, height = 0;  // of the whole image, as the servers said
    Region region;              // what was rendered
    int tile_size = 0;          // as chosen or given
    std::uint64_t rays = 0, samples = 0;
    int tiles = 0;
    int retries = 0;
    std::vector<std::string> retry_log;  // one line a retried attempt: tile, server, why
    std::vector<ServerReport> servers;
    // What the servers said reading the scene replaced or left out (their scene answers'
    // "warnings"), each once however many servers said it, in the order first said; and how
    // many more a server left out of its list (the most any one did).
    std::vector<SceneWarning> warnings;
    std::uint64_t warnings_more = 0;
    // Where the time went: hashing, asking and uploading before the first tile (wall time,
    // plus any upload again later), the servers' World builds (the longest server's), the
    // servers' tracing and encoding (summed over tiles, from their answer headers), the rest
    // of the tile requests' time (transfer and queueing), decoding and stitching here, and
    // the wall time of the whole.
    double upload_s = 0, build_s = 0;
    double trace_s = 0, encode_s = 0, transfer_s = 0, stitch_s = 0, wall_s = 0;
};

struct DistributedError {
    bool invalid_scene = false;  // a server refused the scene itself (exit status 2)
    bool usage = false;          // choose_region refused, or the region does not fit
    std::string message;
};

// Renders `scene_text` (JSON or NFF), which is not parsed here: the servers validate it and
// say its size.
Expected<DistributedResult, DistributedError> render_distributed(std::string_view scene_text,
                                                                 const DistributedOptions& options);

// The same for a scene that names files (a mesh's "file", an OBJ's mtllib, textures): they
// go with the scene to each server as a multipart body (docs/http-api.md "Files"), and the
// scene's id covers them (scene_id.h). `files` by the paths the scene names them by, as
// DiskFiles (disk_files.h) reads them.
Expected<DistributedResult, DistributedError> render_distributed(std::string_view scene_text,
                                                                 const SceneFileParts& files,
                                                                 const DistributedOptions& options);

}  // namespace tessera::client
