// The server's counters and the Prometheus text format (version 0.0.4) they are read in:
// requests by route and status, render seconds as a histogram, rays traced, renders by
// outcome, and gauges (queue length, renders in flight, event streams, jobs kept) read at
// scrape time.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace tessera::server {

// The kept scenes' cache (scene_cache.h), read whole at scrape time: its gauges and counters.
struct SceneCacheCounts {
    std::uint64_t bytes = 0;  // Worlds kept, with each entry's own bookkeeping
    std::uint64_t scenes = 0;
    std::uint64_t budget_bytes = 0;  // --scene-cache-mb
    std::uint64_t hits = 0;          // lookups of a scene by id that found it
    std::uint64_t misses = 0;        // ... that did not (an upload that builds is one)
    std::uint64_t evictions = 0;     // scenes dropped for room (a DELETE is not one)
    std::uint64_t builds = 0;        // Worlds built for uploads
};

// Values that are read, not counted: taken from their owners when /metrics is asked for.
struct Gauges {
    int queue_length = 0;
    int renders_in_flight = 0;
    int event_streams = 0;
    std::size_t jobs_kept = 0;
    std::uint64_t renders_accepted = 0;  // a counter, read where the gauges are
    SceneCacheCounts scene_cache;
};

class Metrics {
  public:
    // Upper bounds of the render-seconds buckets (the +Inf bucket comes on top).
    static constexpr std::array<double, 14> kBuckets = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                                        1,     2.5,  5,     10,   30,  120,  600};

    // One answered request; `route` is the route's pattern ("/v1/jobs/{id}"), never the raw
    // path, so that the number of series stays bounded.
    void count_request(std::string_view route, int status);

    // One render that ended: its trace seconds (observed only for finished renders), the rays
    // it traced (whatever the outcome), and the outcome ("done", "failed", "cancelled").
    void count_render(std::string_view outcome, double seconds, std::uint64_t rays);

    // One encode of an unfinished job's image (its snapshot, see jobs.h).
    void count_image_encode();

    // The warnings of one scene read from a request's body (a render, a job, an upload that
    // builds); a render of a kept scene by id reads nothing and counts nothing.
    void count_scene_warnings(std::size_t warnings);

    // The exposition text.
    std::string text(const Gauges& gauges) const;

  private:
    mutable std::mutex mutex_;
    std::map<std::pair<std::string, int>, std::uint64_t> requests_;
    std::map<std::string, std::uint64_t> renders_;
    std::array<std::uint64_t, kBuckets.size()> bucket_counts_{};  // not cumulative
    std::uint64_t render_count_ = 0;
    double render_seconds_sum_ = 0;
    std::uint64_t rays_ = 0;
    std::uint64_t image_encodes_ = 0;
    std::uint64_t scene_warnings_ = 0;
};

}  // namespace tessera::server
