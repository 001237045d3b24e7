// Renders as jobs: each accepted render (a job of POST /v1/jobs, or the render behind one
// POST /v1/render answer) is a Job that runs on the RenderPool, reports its tiles as they
// finish, can be stopped (DELETE, a client gone, the time limit, a drain), and ends in exactly
// one of done, failed or cancelled. The JobManager admits jobs, finds them by id, and forgets
// finished ones after a bounded time and number.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api_error.h"
#include "metrics.h"
#include "render_pool.h"
#include "request_checks.h"
#include "tessera/expected.h"
#include "tessera/image.h"
#include "tessera/region.h"
#include "tessera/render.h"
#include "watchdog.h"

namespace tessera::server {

enum class JobState { queued, running, done, failed, cancelled };

// "queued", "running", "done", "failed", "cancelled": as the API writes them.
std::string_view state_name(JobState state);
inline bool is_final(JobState s) {
    return s == JobState::done || s == JobState::failed || s == JobState::cancelled;
}

// Why a job was asked to stop; the first reason given is the one that counts.
enum class StopReason { none, user, timeout, disconnect, drain };

// Side of the square tiles the server renders in (the CLI's default too): the unit of
// progress, of the events, and of how soon a cancel is seen (the tracer checks before every
// row of a tile).
inline constexpr int kTileSize = 32;

struct JobStatus {
    JobState state = JobState::queued;
    int tiles_done = 0;
    int tiles_total = 0;
    double elapsed_ms = 0;             // since it was accepted; frozen once it ends
    std::optional<ApiError> error;     // why it failed, or why it was cancelled if not asked to
    std::optional<RenderStats> stats;  // once tracing has ended (partial when stopped)
    double encode_ms = 0;              // encoding the final image, once done
    Region region;                     // the pixels it renders (its image's size)
    ImageFormat format = ImageFormat::png;
    // Its scene's warnings (RenderRequest::warnings), shared: never changed once accepted.
    std::shared_ptr<const std::vector<SceneWarning>> warnings;
};

// The job's image: final once it is done; before that, the tiles done so far on black.
// Before it ends, one encoded snapshot is kept and shared by every request, re-encoded only
// when tiles finished since and at least kSnapshotInterval passed: a client that polls the
// image as fast as it can costs one encode a second, however many ask.
inline constexpr std::chrono::milliseconds kSnapshotInterval{1000};

struct JobImage {
    std::shared_ptr<const std::vector<std::uint8_t>> bytes;
    JobStatus status;  // as of the bytes
};

// What happened since a subscriber last looked.
struct JobEvents {
    std::vector<Region> tiles;       // tiles finished since `from`, in the order they finished
    std::size_t next = 0;            // the `from` for the next call
    std::optional<JobStatus> ended;  // set once the job has ended and `tiles` holds the last ones
};

class Job : public std::enable_shared_from_this<Job> {
  public:
    // `keep_progress`: record tiles and the image so far (a job); a /v1/render answer needs
    // neither.
    Job(std::string id, RenderRequest request, bool keep_progress, Metrics& metrics);
    Job(const Job&) = delete;
    Job& operator=(const Job&) = delete;

    const std::string& id() const { return id_; }
    // Who made it (RenderRequest::owner); set before the job exists and never changed.
    const std::string& owner() const { return request_.owner; }
    JobStatus status() const;
    JobImage image() const;

    // Tile events from index `from` on; waits up to `wait` while there is nothing new.
    JobEvents events_since(std::size_t from, std::chrono::milliseconds wait) const;
    // Waits up to `wait` for the job to end; true when it has.
    bool wait_ended(std::chrono::milliseconds wait) const;

    // Asks the job to stop: a queued job is cancelled at once (and its place in the queue
    // given back), a running one at its next tile row. False when it had already ended.
    bool stop(StopReason reason);

    // How to take the job back from the render pool's queue (set once it is admitted).
    void set_withdraw(RenderPool::Withdraw withdraw);

    // When it ended, if it has; and the memory its results hold (for retention).
    std::optional<std::chrono::steady_clock::time_point> ended_at() const;
    std::size_t bytes_held() const;

    // The render itself, on a RenderPool thread: `threads` tracing threads, stopped by the
    // watchdog after `timeout_s`; gives its slot back just before it reports its end.
    void run(int threads, int timeout_s, Watchdog& watchdog, const RenderPool::FreeSlot& free_slot);

  private:
    void tile_finished(const Region& tile, const Image& image);
    JobStatus status_locked() const;
    // The snapshot as of now, if it is current (see kSnapshotInterval); mutex_ held.
    std::shared_ptr<const std::vector<std::uint8_t>> current_snapshot_locked() const;
    void end_locked(JobState state, std::optional<ApiError> error);
    // The error a job stopped for `reason` ends with (nothing when the user asked).
    std::optional<ApiError> stop_error(int timeout_s) const;

    const std::string id_;
    const bool keep_progress_;
    Metrics& metrics_;
    const std::chrono::steady_clock::time_point accepted_ = std::chrono::steady_clock::now();
    std::atomic<bool> cancel_{false};  // the renderer's cancel flag

    mutable std::mutex mutex_;
    mutable std::condition_variable changed_;  // a tile finished, or the job ended
    RenderRequest request_;                    // its scene is released once the World is built
    const std::shared_ptr<const std::vector<SceneWarning>> warnings_;
    Transfer transfer_ = Transfer::srgb;
    JobState state_ = JobState::queued;
    StopReason stop_reason_ = StopReason::none;
    int tiles_done_ = 0;
    int tiles_total_ = 0;
    std::vector<Region> tiles_;  // finished, in order (keep_progress_ only)
    Image progress_;             // the image so far, region-sized (keep_progress_, while running)
    std::shared_ptr<const std::vector<std::uint8_t>> bytes_;  // the encoded image once ended
    // The image so far, encoded (kSnapshotInterval), with the tiles it holds and its time;
    // encode_mutex_ lets one request at a time encode it, the others then take its result.
    mutable std::mutex encode_mutex_;
    mutable std::shared_ptr<const std::vector<std::uint8_t>> snapshot_;
    mutable int snapshot_tiles_ = -1;
    mutable std::chrono::steady_clock::time_point snapshot_at_;
    std::optional<ApiError> error_;
    std::optional<RenderStats> stats_;
    double encode_ms_ = 0;
    std::optional<std::chrono::steady_clock::time_point> ended_;
    RenderPool::Withdraw withdraw_;
};

struct JobSettings {
    int concurrent = 1;
    int queue = 0;
    int threads = 0;  // tracing threads per render
    int render_timeout_s = 600;
    int max_jobs = 100;  // finished jobs kept
    int job_ttl_s = 600;
    std::size_t max_bytes_kept = std::size_t{1} << 30;  // images of finished jobs, in all
};

class JobManager {
  public:
    JobManager(JobSettings settings, Metrics& metrics);
    ~JobManager();  // stops every render, then waits for them
    JobManager(const JobManager&) = delete;
    JobManager& operator=(const JobManager&) = delete;

    // Admits a render: a job to find later by id (`keep`), or one only its caller holds.
    // Refused with 503 when every slot and queue place is taken, or while draining.
    Expected<std::shared_ptr<Job>, ApiError> start(RenderRequest request, bool keep);

    // Builds the scene's World on the render pool, as a render would (a slot, or a place in
    // the queue, else 503), and waits for it: an upload of a scene to keep.
    Expected<std::shared_ptr<const World>, ApiError> build_world(const ValidScene& scene);

    // The job with this id; nothing when there is none or it has been forgotten.
    std::shared_ptr<Job> find(std::string_view id);

    // What start() would answer now (nothing: it would admit).
    std::optional<ApiError> admission() const;

    // Drain: refuse new renders from now on; those accepted still run.
    void stop_accepting();
    // Waits until no render is queued or running, or the deadline; true when none is.
    bool wait_idle(std::chrono::steady_clock::time_point deadline) const;
    // Stops every render not yet ended.
    void stop_all(StopReason reason);

    int queued() const { return pool_.queued(); }
    int running() const { return pool_.running(); }
    std::uint64_t accepted() const { return pool_.accepted(); }
    std::size_t kept();

  private:
    void forget_old_locked();

    const JobSettings settings_;
    Metrics& metrics_;
    Watchdog watchdog_;
    std::mutex mutex_;
    std::map<std::string, std::shared_ptr<Job>, std::less<>> jobs_;  // kept jobs by id
    std::vector<std::weak_ptr<Job>> active_;  // every job not known to have ended
    RenderPool pool_;  // last: destroyed first, so its threads finish before the rest goes
};

}  // namespace tessera::server
