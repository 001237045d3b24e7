#include "jobs.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <future>
#include <new>
#include <random>

#include "tessera/image_io.h"
#include "tessera/world.h"

namespace tessera::server {

namespace {

using Clock = std::chrono::steady_clock;

int tile_count(const Region& r) {
    return static_cast<int>(plan_tiles(r, kTileSize).size());
}

std::shared_ptr<const std::vector<std::uint8_t>> share(std::vector<std::uint8_t> bytes) {
    return std::make_shared<const std::vector<std::uint8_t>>(std::move(bytes));
}

// How long a client should wait before trying a server that is shutting down again.
constexpr int kDrainRetryAfterS = 5;
// ... and one that is full: about the time a small render takes to free a slot.
constexpr int kBusyRetryAfterS = 1;

}  // namespace

std::string_view state_name(JobState state) {
    switch (state) {
        case JobState::queued:
            return "queued";
        case JobState::running:
            return "running";
        case JobState::done:
            return "done";
        case JobState::failed:
            return "failed";
        case JobState::cancelled:
            return "cancelled";
    }
    return "failed";
}

// ---- Job ----

Job::Job(std::string id, RenderRequest request, bool keep_progress, Metrics& metrics)
    : id_(std::move(id)),
      keep_progress_(keep_progress),
      metrics_(metrics),
      request_(std::move(request)),
      warnings_(std::make_shared<const std::vector<SceneWarning>>(std::move(request_.warnings))),
      transfer_(request_.world ? request_.transfer : request_.scene.scene().render.transfer),
      tiles_total_(tile_count(request_.region)) {}

JobStatus Job::status_locked() const {
    JobStatus s;
    s.state = state_;
    s.tiles_done = tiles_done_;
    s.tiles_total = tiles_total_;
    s.elapsed_ms =
        std::chrono::duration<double, std::milli>(ended_.value_or(Clock::now()) - accepted_)
            .count();
    s.error = error_;
    s.stats = stats_;
    s.encode_ms = encode_ms_;
    s.region = request_.region;
    s.format = request_.query.format;
    s.warnings = warnings_;
    return s;
}

JobStatus Job::status() const {
    const std::lock_guard lock(mutex_);
    return status_locked();
}

std::shared_ptr<const std::vector<std::uint8_t>> Job::current_snapshot_locked() const {
    // An ended job's snapshot never changes again (tiles are all in, progress_ is gone).
    if (!snapshot_ || is_final(state_)) return snapshot_;
    if (snapshot_tiles_ == tiles_done_) return snapshot_;
    if (Clock::now() - snapshot_at_ < kSnapshotInterval) return snapshot_;
    return nullptr;
}

JobImage Job::image() const {
    {
        const std::lock_guard lock(mutex_);
        if (bytes_) return {bytes_, status_locked()};
        if (auto snapshot = current_snapshot_locked()) return {snapshot, status_locked()};
    }
    // One request encodes; those that waited for it here take its snapshot below.
    const std::lock_guard encoding(encode_mutex_);
    std::unique_lock lock(mutex_);
    if (bytes_) return {bytes_, status_locked()};
    if (auto snapshot = current_snapshot_locked()) return {snapshot, status_locked()};
    // Not ended (or ended before it started): the tiles so far, on black. Encoded outside the
    // lock, so that the tracer's tile reports do not wait for the encoder.
    Image copy =
        progress_.width() > 0 ? progress_ : Image(request_.region.width, request_.region.height);
    JobStatus status = status_locked();
    lock.unlock();
    auto bytes = share(encode(copy, status.format, transfer_));
    copy = Image();
    metrics_.count_image_encode();
    lock.lock();
    if (bytes_) return {bytes_, status_locked()};  // it ended meanwhile: its final image
    snapshot_ = bytes;
    snapshot_tiles_ = status.tiles_done;
    snapshot_at_ = Clock::now();
    return {std::move(bytes), std::move(status)};
}

JobEvents Job::events_since(std::size_t from, std::chrono::milliseconds wait) const {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, wait, [&] { return tiles_.size() > from || is_final(state_); });
    JobEvents events;
    if (from < tiles_.size()) events.tiles.assign(tiles_.begin() + from, tiles_.end());
    events.next = std::max(from, tiles_.size());
    // Tiles are recorded before the job ends, under this lock: once it has ended, `tiles`
    // holds every tile not handed out before.
    if (is_final(state_)) events.ended = status_locked();
    return events;
}

bool Job::wait_ended(std::chrono::milliseconds wait) const {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, wait, [&] { return is_final(state_); });
}

std::optional<Clock::time_point> Job::ended_at() const {
    const std::lock_guard lock(mutex_);
    return ended_;
}

std::size_t Job::bytes_held() const {
    const std::lock_guard lock(mutex_);
    const std::size_t snapshot = snapshot_ && snapshot_ != bytes_ ? snapshot_->size() : 0;
    return (bytes_ ? bytes_->size() : 0) + snapshot + progress_.pixel_count() * 3 * sizeof(float);
}

std::optional<ApiError> Job::stop_error(int timeout_s) const {
    switch (stop_reason_) {
        case StopReason::timeout:
            return render_timeout(timeout_s);
        case StopReason::disconnect:
            return client_closed();
        case StopReason::drain:
            return draining(kDrainRetryAfterS);
        case StopReason::user:
        case StopReason::none:
            break;
    }
    return std::nullopt;
}

void Job::end_locked(JobState state, std::optional<ApiError> error) {
    state_ = state;
    error_ = std::move(error);
    ended_ = Clock::now();
    progress_ = Image();  // the bytes hold what is left of it
    request_.scene = ValidScene();
    request_.world.reset();  // a kept scene's World is no longer held by this job
    const RenderStats stats = stats_.value_or(RenderStats{});
    metrics_.count_render(state_name(state), stats.ms / 1000, stats.rays());
    changed_.notify_all();
}

bool Job::stop(StopReason reason) {
    const std::lock_guard lock(mutex_);
    if (is_final(state_)) return false;
    if (stop_reason_ == StopReason::none) stop_reason_ = reason;
    cancel_.store(true);
    // A queued job ends now; a running one when the tracer sees the flag (run() ends it).
    if (state_ == JobState::queued) {
        if (withdraw_) withdraw_();
        // Its image is the black one of the queue: the snapshot if one was made, else
        // image() encodes it once (it stays the snapshot of an ended job).
        bytes_ = snapshot_;
        end_locked(JobState::cancelled, stop_error(0));
    }
    return true;
}

void Job::set_withdraw(RenderPool::Withdraw withdraw) {
    const std::lock_guard lock(mutex_);
    withdraw_ = std::move(withdraw);
}

void Job::tile_finished(const Region& tile, const Image& image) {
    const std::lock_guard lock(mutex_);
    ++tiles_done_;
    if (keep_progress_) {
        // Only this tile's pixels are final in `image` (the others are still being written),
        // so only they are copied.
        const Region& r = request_.region;
        const std::size_t row_floats = static_cast<std::size_t>(tile.width) * 3;
        for (int y = tile.y; y < tile.y + tile.height; ++y) {
            const std::size_t offset =
                (static_cast<std::size_t>(y - r.y) * r.width + (tile.x - r.x)) * 3;
            std::memcpy(progress_.data() + offset, image.data() + offset,
                        row_floats * sizeof(float));
        }
        tiles_.push_back(tile);
    }
    changed_.notify_all();
}

void Job::run(int threads, int timeout_s, Watchdog& watchdog,
              const RenderPool::FreeSlot& free_slot) {
    {
        const std::lock_guard lock(mutex_);
        if (state_ != JobState::queued) return;  // cancelled while it waited
        state_ = JobState::running;
    }
    const std::weak_ptr<Job> weak = weak_from_this();
    const Watchdog::Ticket deadline = watchdog.arm(std::chrono::seconds(timeout_s), [weak] {
        if (const auto job = weak.lock()) job->stop(StopReason::timeout);
    });

    std::optional<ApiError> failure;
    std::vector<std::uint8_t> bytes;
    bool cancelled = false;
    try {
        if (keep_progress_) {
            Image blank(request_.region.width, request_.region.height);
            const std::lock_guard lock(mutex_);
            progress_ = std::move(blank);
        }
        std::shared_ptr<const World> world = request_.world;
        if (!world) {
            world = std::make_shared<const World>(request_.scene, threads);
            // The World holds what tracing needs; the scene can go (meshes can be large).
            const std::lock_guard lock(mutex_);
            request_.scene = ValidScene();
        }
        RenderOptions options;
        options.region = request_.region;
        options.threads = threads;
        options.tile_size = kTileSize;
        options.cancel = &cancel_;
        options.on_tile = [this](const Region& tile, const Image& image, std::uint64_t) {
            tile_finished(tile, image);
        };
        RenderResult result = render(*world, options);
        world.reset();
        {
            const std::lock_guard lock(mutex_);
            stats_ = result.stats;
        }
        cancelled = result.cancelled;
        if (!cancelled) {
            const auto encode_start = std::chrono::steady_clock::now();
            bytes = encode(result.image, request_.query.format, transfer_);
            const std::lock_guard lock(mutex_);
            encode_ms_ = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - encode_start)
                             .count();
        }
    } catch (const SceneException& e) {
        failure = scene_refused(e.error());
    } catch (const std::bad_alloc&) {
        failure = out_of_memory();
    } catch (const std::exception& e) {
        // The library's message is for the operator, not the client.
        std::fprintf(stderr, "tessera-server: job %s: internal error: %s\n", id_.c_str(), e.what());
        failure = internal("the render failed");
    }
    watchdog.disarm(deadline);

    // What is left of a stopped job's image is kept, encoded, for GET .../image.
    std::shared_ptr<const std::vector<std::uint8_t>> partial;
    if (keep_progress_ && (cancelled || failure)) {
        try {
            Image copy;
            {
                const std::lock_guard lock(mutex_);
                copy = progress_;
            }
            if (copy.width() > 0) partial = share(encode(copy, request_.query.format, transfer_));
        } catch (const std::bad_alloc&) {
            // Then GET .../image encodes black instead.
        }
    }

    free_slot();
    const std::lock_guard lock(mutex_);
    if (failure) {
        bytes_ = partial;
        end_locked(JobState::failed, std::move(failure));
    } else if (cancelled) {
        bytes_ = partial;
        const auto why = stop_error(timeout_s);
        // The time limit is a failure of the render; any other stop is a cancellation.
        end_locked(stop_reason_ == StopReason::timeout ? JobState::failed : JobState::cancelled,
                   why);
    } else {
        bytes_ = share(std::move(bytes));
        end_locked(JobState::done, std::nullopt);
    }
}

// ---- JobManager ----

JobManager::JobManager(JobSettings settings, Metrics& metrics)
    : settings_(settings), metrics_(metrics), pool_(settings.concurrent, settings.queue) {}

JobManager::~JobManager() {
    pool_.stop_accepting();
    stop_all(StopReason::drain);
    // pool_ is destroyed first (declared last) and waits for its threads.
}

namespace {

std::string new_job_id() {
    // 128 bits from the system's random source: ids are the only key to a job's image, so
    // they must not be guessable.
    static std::mutex mutex;
    static std::random_device device;
    const std::lock_guard lock(mutex);
    static constexpr char kHex[] = "0123456789abcdef";
    std::string id;
    for (int i = 0; i < 4; ++i) {
        std::uint32_t word = device();
        for (int j = 0; j < 8; ++j) {
            id += kHex[word & 15];
            word >>= 4;
        }
    }
    return id;
}

std::optional<ApiError> refusal(RenderPool::Admission a) {
    switch (a) {
        case RenderPool::Admission::accepted:
            return std::nullopt;
        case RenderPool::Admission::full:
            return busy(kBusyRetryAfterS);
        case RenderPool::Admission::draining:
            return draining(kDrainRetryAfterS);
    }
    return std::nullopt;
}

}  // namespace

std::optional<ApiError> JobManager::admission() const {
    return refusal(pool_.admission());
}

Expected<std::shared_ptr<Job>, ApiError> JobManager::start(RenderRequest request, bool keep) {
    auto job = std::make_shared<Job>(new_job_id(), std::move(request), keep, metrics_);
    const int threads = settings_.threads;
    const int timeout_s = settings_.render_timeout_s;
    RenderPool::Submitted submitted =
        pool_.submit([job, threads, timeout_s, this](const RenderPool::FreeSlot& free_slot) {
            job->run(threads, timeout_s, watchdog_, free_slot);
        });
    if (auto refused = refusal(submitted.admission)) return Unexpected{*refused};
    job->set_withdraw(std::move(submitted.withdraw));
    const std::lock_guard lock(mutex_);
    forget_old_locked();
    if (keep) jobs_.emplace(job->id(), job);
    active_.push_back(job);
    return job;
}

Expected<std::shared_ptr<const World>, ApiError> JobManager::build_world(const ValidScene& scene) {
    using Built = Expected<std::shared_ptr<const World>, ApiError>;
    auto promise = std::make_shared<std::promise<Built>>();
    std::future<Built> built = promise->get_future();
    const int threads = settings_.threads;
    // The task holds `scene` by reference: this call waits for it (an accepted task always
    // runs, the pool's destructor waits for it).
    const RenderPool::Submitted submitted =
        pool_.submit([promise, &scene, threads](const RenderPool::FreeSlot&) {
            try {
                promise->set_value(std::make_shared<const World>(scene, threads));
            } catch (const SceneException& e) {
                promise->set_value(Unexpected{scene_refused(e.error())});
            } catch (const std::bad_alloc&) {
                promise->set_value(Unexpected{out_of_memory()});
            } catch (const std::exception& e) {
                promise->set_value(Unexpected{internal(e.what())});
            }
        });
    if (auto refused = refusal(submitted.admission)) return Unexpected{*refused};
    return built.get();
}

std::shared_ptr<Job> JobManager::find(std::string_view id) {
    const std::lock_guard lock(mutex_);
    forget_old_locked();
    const auto it = jobs_.find(id);
    return it == jobs_.end() ? nullptr : it->second;
}

void JobManager::stop_accepting() {
    pool_.stop_accepting();
}

bool JobManager::wait_idle(std::chrono::steady_clock::time_point deadline) const {
    return pool_.wait_idle(deadline);
}

void JobManager::stop_all(StopReason reason) {
    std::vector<std::shared_ptr<Job>> jobs;
    {
        const std::lock_guard lock(mutex_);
        for (const auto& weak : active_) {
            if (auto job = weak.lock()) jobs.push_back(std::move(job));
        }
    }
    for (const auto& job : jobs)
        job->stop(reason);
}

std::size_t JobManager::kept() {
    const std::lock_guard lock(mutex_);
    forget_old_locked();
    return jobs_.size();
}

void JobManager::forget_old_locked() {
    const auto now = Clock::now();
    std::erase_if(active_, [](const std::weak_ptr<Job>& weak) {
        const auto job = weak.lock();
        return !job || job->ended_at().has_value();
    });
    // Finished jobs, oldest first; those past their time go, then the oldest beyond the count
    // or the memory budget. Each job's bytes are read once: an ended job's image asked for
    // meanwhile (a job cancelled before it started gets one then) would have made the sum
    // taken off larger than the sum added, and the unsigned total wrap round to "too big",
    // forgetting every finished job, one that ended a moment ago too.
    struct Finished {
        Clock::time_point ended;
        std::string id;
        std::size_t bytes;
        bool operator<(const Finished& o) const {
            return ended < o.ended || (ended == o.ended && id < o.id);
        }
    };
    std::vector<Finished> finished;
    std::size_t bytes = 0;
    for (const auto& [id, job] : jobs_) {
        if (const auto ended = job->ended_at()) {
            finished.push_back({*ended, id, job->bytes_held()});
            bytes += finished.back().bytes;
        }
    }
    std::sort(finished.begin(), finished.end());
    const auto ttl = std::chrono::seconds(settings_.job_ttl_s);
    std::size_t left = finished.size();
    for (const Finished& f : finished) {
        const bool too_old = now - f.ended >= ttl;
        const bool too_many = left > static_cast<std::size_t>(settings_.max_jobs);
        const bool too_big = bytes > settings_.max_bytes_kept;
        if (!too_old && !too_many && !too_big) break;
        jobs_.erase(f.id);
        bytes -= f.bytes;
        --left;
    }
}

}  // namespace tessera::server
