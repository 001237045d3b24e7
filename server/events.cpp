#include "events.h"

#include "job_json.h"

namespace tessera::server {

namespace {

// A comment line this often when nothing else is sent: proxies keep the stream open, and a
// peer that has gone shows up as a failed write.
constexpr std::chrono::seconds kHeartbeat{15};

std::string event(std::string_view name, std::size_t id, const nlohmann::json& data) {
    return "id: " + std::to_string(id) + "\nevent: " + std::string(name) +
           "\ndata: " + json_text(data) + "\n\n";
}

}  // namespace

std::string tile_event(std::size_t id, const Region& tile) {
    return event("tile", id, {{"x", tile.x}, {"y", tile.y}, {"w", tile.width}, {"h", tile.height}});
}

std::string end_event(std::size_t id, const JobStatus& status) {
    return event(state_name(status.state), id, status_json(status));
}

EventStream::EventStream(std::shared_ptr<const Job> job, std::size_t last_seen)
    : job_(std::move(job)), last_seen_(last_seen), next_tile_(last_seen) {}

bool EventStream::seen_everything() const {
    const JobStatus s = job_->status();
    return is_final(s.state) && last_seen_ > static_cast<std::size_t>(s.tiles_done);
}

std::string EventStream::next(std::chrono::milliseconds wait) {
    if (ended_) return "";
    const JobEvents events = job_->events_since(next_tile_, wait);
    std::string text;
    std::size_t id = next_tile_;
    for (const Region& tile : events.tiles)
        text += tile_event(++id, tile);
    next_tile_ = events.next;
    if (events.ended) {
        ended_ = true;
        // Its id follows the last tile's; a subscriber that has seen it gets nothing more.
        if (last_seen_ <= next_tile_) text += end_event(next_tile_ + 1, *events.ended);
    }
    const auto now = std::chrono::steady_clock::now();
    if (text.empty() && now - last_write_ >= kHeartbeat) text = ": keep-alive\n\n";
    if (!text.empty()) last_write_ = now;
    return text;
}

}  // namespace tessera::server
