// The command line of tessera-server (docs/cli.md, docs/http-api.md): every flag with its
// default and its TESSERA_* environment variable, parsed and checked into plain values before
// anything starts. A flag beats its environment variable; a bad value names the flag.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tessera/expected.h"

namespace tessera::server {

// --max-rays' default: a render's worst-case ray count (every branch of every ray tree to
// max_depth) above which it is refused. About 1e11 rays is hours of tracing on one machine.
inline constexpr double kDefaultMaxRays = 1e11;

// What one request may ask for; a request over any of these is refused before any work.
struct Limits {
    std::uint64_t max_body_bytes = 64ull << 20;  // --max-body-mb, in MiB on the command line
    std::int64_t max_pixels = 16'000'000;        // pixels rendered: the region's, else the image's
    int max_samples = 4096;  // camera samples per pixel (adaptive maximum included) and shadow
                             // rays per area light
    int max_depth = 32;      // render.max_depth
    std::uint64_t max_triangles = 10'000'000;  // tessera::triangle_count(scene)
    double max_rays = kDefaultMaxRays;         // the worst-case rays of tessera::worst_case_rays
};

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 8080;  // 0: any free port (tests)
    int threads = 0;  // tracing threads per render; 0: one per hardware thread
    Limits limits;
    int max_concurrent = 1;  // renders traced at once; the parser's default is the core count
    int max_queue = 64;      // renders accepted but waiting for a free slot
    int max_streams = 16;    // event streams open at once (each holds an HTTP worker)
    int render_timeout_s = 600;
    int request_timeout_s = 60;  // a request's headers and body must arrive within this
    int drain_timeout_s = 30;
    int max_jobs = 100;   // finished jobs kept for GET; the oldest is forgotten first
    int job_ttl_s = 600;  // a finished job is forgotten this long after it finished
    // Memory for kept scenes' Worlds (--scene-cache-mb; 0 keeps none). 1 GiB holds a scene of
    // a few million triangles, or many small ones, beside the renders' own memory.
    std::uint64_t scene_cache_bytes = std::uint64_t{1024} << 20;
    std::string examples_dir;     // empty: the default places (examples.h)
    std::string charts_dir;       // empty: the default places (charts.h)
    std::string token_file;       // empty: no tokens, every request may render (tokens.h)
    bool metrics_public = false;  // /metrics without a token even with --token-file
    std::vector<std::string> allowed_hosts;  // Host names answered on a loopback bind, besides
                                             // the loopback's own (origin_check.h)
};

// `--help` or `--version`: the text to print on standard output, then exit 0.
struct ShowText {
    std::string text;
};

struct UsageError {
    std::string message;  // the whole line, "tessera-server: " first
};

// Looks up an environment variable; nothing when it is unset.
using Environment = std::function<std::optional<std::string>(const std::string& name)>;

// The process's own environment (getenv).
Environment process_environment();

using ParsedCommandLine = std::variant<ShowText, ServerOptions>;

// Parses the arguments after the program name, with `env` for the TESSERA_* fallbacks.
Expected<ParsedCommandLine, UsageError> parse_server_options(std::span<const std::string_view> args,
                                                             const Environment& env);

}  // namespace tessera::server
