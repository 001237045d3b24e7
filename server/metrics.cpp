#include "metrics.h"

#include <charconv>

namespace tessera::server {

namespace {

// A value as Prometheus reads it: the shortest text that reads back as the same double.
std::string number(double v) {
    char buffer[32];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
    return ec == std::errc() ? std::string(buffer, end) : "NaN";
}

// Label values may hold any text; the format escapes backslash, quote and newline.
std::string label_value(std::string_view v) {
    std::string out;
    for (char c : v) {
        if (c == '\\' || c == '"') {
            out += '\\';
            out += c;
        } else if (c == '\n') {
            out += "\\n";
        } else {
            out += c;
        }
    }
    return out;
}

void header(std::string& out, std::string_view name, std::string_view type, std::string_view help) {
    out += "# HELP ";
    out += name;
    out += ' ';
    out += help;
    out += "\n# TYPE ";
    out += name;
    out += ' ';
    out += type;
    out += '\n';
}

}  // namespace

void Metrics::count_request(std::string_view route, int status) {
    const std::lock_guard lock(mutex_);
    ++requests_[{std::string(route), status}];
}

void Metrics::count_render(std::string_view outcome, double seconds, std::uint64_t rays) {
    const std::lock_guard lock(mutex_);
    ++renders_[std::string(outcome)];
    rays_ += rays;
    if (outcome != "done") return;
    ++render_count_;
    render_seconds_sum_ += seconds;
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
        if (seconds <= kBuckets[i]) {
            ++bucket_counts_[i];
            break;
        }
    }
}

void Metrics::count_image_encode() {
    const std::lock_guard lock(mutex_);
    ++image_encodes_;
}

void Metrics::count_scene_warnings(std::size_t warnings) {
    const std::lock_guard lock(mutex_);
    scene_warnings_ += warnings;
}

std::string Metrics::text(const Gauges& gauges) const {
    const std::lock_guard lock(mutex_);
    std::string out;
    header(out, "tessera_http_requests_total", "counter",
           "HTTP requests answered, by route and status.");
    for (const auto& [key, count] : requests_) {
        out += "tessera_http_requests_total{route=\"" + label_value(key.first) + "\",status=\"" +
               std::to_string(key.second) + "\"} " + std::to_string(count) + "\n";
    }

    header(out, "tessera_render_seconds", "histogram",
           "Trace time of renders that finished, in seconds.");
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
        cumulative += bucket_counts_[i];
        out += "tessera_render_seconds_bucket{le=\"" + number(kBuckets[i]) + "\"} " +
               std::to_string(cumulative) + "\n";
    }
    out += "tessera_render_seconds_bucket{le=\"+Inf\"} " + std::to_string(render_count_) + "\n";
    out += "tessera_render_seconds_sum " + number(render_seconds_sum_) + "\n";
    out += "tessera_render_seconds_count " + std::to_string(render_count_) + "\n";

    header(out, "tessera_renders_total", "counter",
           "Renders that ended, by outcome (done, failed, cancelled).");
    for (const auto& [outcome, count] : renders_) {
        out += "tessera_renders_total{outcome=\"" + label_value(outcome) + "\"} " +
               std::to_string(count) + "\n";
    }

    header(out, "tessera_rays_total", "counter",
           "Rays traced (camera, shadow, reflection, refraction), by every render.");
    out += "tessera_rays_total " + std::to_string(rays_) + "\n";

    header(out, "tessera_job_image_encodes_total", "counter",
           "Snapshots encoded of images of jobs not yet ended (at most one a second a job).");
    out += "tessera_job_image_encodes_total " + std::to_string(image_encodes_) + "\n";

    header(out, "tessera_scene_warnings_total", "counter",
           "Warnings of the scenes read from request bodies (a normal replaced, a statement "
           "ignored, a part not named), as the answers carry them.");
    out += "tessera_scene_warnings_total " + std::to_string(scene_warnings_) + "\n";

    header(out, "tessera_renders_accepted_total", "counter",
           "Renders and jobs accepted (given a slot or a place in the queue).");
    out += "tessera_renders_accepted_total " + std::to_string(gauges.renders_accepted) + "\n";
    header(out, "tessera_render_queue_length", "gauge", "Renders accepted and waiting for a slot.");
    out += "tessera_render_queue_length " + std::to_string(gauges.queue_length) + "\n";
    header(out, "tessera_renders_in_flight", "gauge", "Renders being traced now.");
    out += "tessera_renders_in_flight " + std::to_string(gauges.renders_in_flight) + "\n";
    header(out, "tessera_event_streams", "gauge", "Job event streams open now.");
    out += "tessera_event_streams " + std::to_string(gauges.event_streams) + "\n";
    header(out, "tessera_jobs_kept", "gauge", "Jobs known to GET /v1/jobs/ID, finished or not.");
    out += "tessera_jobs_kept " + std::to_string(gauges.jobs_kept) + "\n";

    const SceneCacheCounts& cache = gauges.scene_cache;
    const auto one = [&out](std::string_view name, std::string_view type, std::string_view help,
                            std::uint64_t value) {
        header(out, name, type, help);
        out += std::string(name) + " " + std::to_string(value) + "\n";
    };
    one("tessera_scene_cache_bytes", "gauge",
        "Memory of the kept scenes' Worlds (BVH included) and their entries, in bytes.",
        cache.bytes);
    one("tessera_scene_cache_scenes", "gauge", "Scenes kept built (PUT /v1/scenes/ID).",
        cache.scenes);
    one("tessera_scene_cache_budget_bytes", "gauge",
        "The kept scenes' memory budget (--scene-cache-mb), in bytes.", cache.budget_bytes);
    one("tessera_scene_cache_hits_total", "counter",
        "Lookups of a kept scene by id (render, HEAD, GET, upload) that found it.", cache.hits);
    one("tessera_scene_cache_misses_total", "counter",
        "Lookups of a kept scene by id that did not find it (an upload that builds included).",
        cache.misses);
    one("tessera_scene_cache_evictions_total", "counter",
        "Kept scenes dropped, least recently used first, to make room for another.",
        cache.evictions);
    one("tessera_scene_builds_total", "counter", "Worlds built for scene uploads.", cache.builds);
    return out;
}

}  // namespace tessera::server
