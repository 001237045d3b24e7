// Rendering one image over many tessera-server instances (or one load balancer in front of
// them): the image is cut into tiles, up to `parallel` of which are in flight at once over
// the servers; a tile that fails or times out is retried on another server; the tiles are
// stitched into the very bytes a one-piece local render gives.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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
    int tile_size = 64;
    int parallel = 0;  // requests in flight in all; 0: two per server
    int retries = 3;   // further attempts for a failed tile, on another server where possible
    // The whole of one tile's request (connecting, sending, the server's render, the answer),
    // however slowly the bytes come: past it the request is dropped and the tile retried.
    int timeout_s = 600;
    // Sent as "Authorization: Bearer TOKEN" on every request when not empty; never printed.
    std::string token;
    ImageFormat format = ImageFormat::png;  // of the result, and of the tiles on the wire
    std::optional<Region> region;           // default: the whole image
    std::function<void(const DistributedProgress&)> on_progress;  // never two calls at once
    const std::atomic<bool>* cancel = nullptr;
};

struct ServerReport {
    std::string url;
    int tiles = 0;     // rendered there
    int failures = 0;  // attempts that failed there
};

struct DistributedResult {
    std::vector<std::uint8_t> image;  // the encoded file
    std::uint64_t rays = 0, samples = 0;
    int tiles = 0;
    int retries = 0;
    std::vector<std::string> retry_log;  // one line a retried attempt: tile, server, why
    std::vector<ServerReport> servers;
    // Where the time went: the servers' tracing and encoding (summed over tiles, from their
    // answer headers), the rest of the requests' time (transfer and queueing), decoding and
    // stitching here, and the wall time of the whole.
    double trace_s = 0, encode_s = 0, transfer_s = 0, stitch_s = 0, wall_s = 0;
};

struct DistributedError {
    bool invalid_scene = false;  // a server refused the scene itself (exit status 2)
    std::string message;
};

// Renders `scene_text` (JSON or NFF; `scene` is it parsed, for the size and transfer curve).
Expected<DistributedResult, DistributedError> render_distributed(std::string_view scene_text,
                                                                 const Scene& scene,
                                                                 const DistributedOptions& options);

}  // namespace tessera::client
