// A job's server-sent events (text/event-stream): one `tile` event per finished tile, with
// data {"x","y","w","h"}, in the order the tiles finished, then exactly one `done`, `failed`
// or `cancelled` event with the job's status, after which the stream ends. Every event has an
// id (tiles 1, 2, ..., the last event one more), so that a subscriber that reconnects with
// Last-Event-ID gets only what it has not seen; one that comes late gets every tile finished
// so far first, so none is ever missed.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "jobs.h"

namespace tessera::server {

// The text of one event.
std::string tile_event(std::size_t id, const Region& tile);
std::string end_event(std::size_t id, const JobStatus& status);

// One subscriber's place in a job's events.
class EventStream {
  public:
    // `last_seen`: the Last-Event-ID the subscriber sent (0: none, start from the first).
    EventStream(std::shared_ptr<const Job> job, std::size_t last_seen);

    // The events that are new, as text; waits up to `wait` while there are none, then gives
    // "" (or a comment line now and then, so that proxies and dead peers are noticed).
    std::string next(std::chrono::milliseconds wait);

    // The last event has been handed out: the stream is over.
    bool ended() const { return ended_; }

    // The subscriber has already seen the last event (a reconnect after the end): answer 204,
    // which tells a browser's EventSource not to reconnect again.
    bool seen_everything() const;

  private:
    std::shared_ptr<const Job> job_;
    std::size_t last_seen_;  // the Last-Event-ID it came with
    std::size_t next_tile_;  // index of the next tile event to send
    bool ended_ = false;
    std::chrono::steady_clock::time_point last_write_ = std::chrono::steady_clock::now();
};

}  // namespace tessera::server
