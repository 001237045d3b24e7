#include "tessera/client/distributed.h"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "tessera/client/terminal_text.h"
#include "tessera/client/tile_answer.h"
#include "tessera/image.h"
#include "tessera/nff.h"
#include "tessera/render.h"

namespace tessera::client {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Ends a request in flight from another thread (cpp-httplib's stop() is thread-safe: it shuts
// the socket, and the request fails). A frame of its own, never inlined, so that
// tests/tsan.supp can name it: the library's lock inside stop() is not seen by TSan, its unlock
// is.
[[gnu::noinline]] void stop_request(httplib::Client& client) {
    client.stop();
}

// One tile's way through the servers.
struct Pending {
    std::size_t tile = 0;
    int attempts = 0;
    std::vector<bool> failed_on;  // per server
};

// What one attempt came back with.
struct Attempt {
    enum class Outcome { done, retry, fatal } outcome = Outcome::fatal;
    std::string why;  // for retry and fatal
    bool invalid_scene = false;
    bool unreachable = false;  // no answer at all
    double request_s = 0, trace_s = 0, encode_s = 0;
    std::uint64_t rays = 0, samples = 0;
    std::string body;
};

// Why a request got no answer, in words.
std::string describe(httplib::Error e) {
    switch (e) {
        case httplib::Error::Connection:
            return "cannot connect (is the server running?)";
        case httplib::Error::ConnectionTimeout:
            return "no connection within 5 s";
        case httplib::Error::Read:
            return "the connection broke, or the answer took too long";
        case httplib::Error::Write:
            return "the connection broke while sending the scene";
        default:
            return "no answer (" + httplib::to_string(e) + ")";
    }
}

double header_ms(const httplib::Response& r, const char* name) {
    const std::string v = r.get_header_value(name);
    return v.empty() ? 0.0 : std::atof(v.c_str()) / 1000;
}

// The server's own error message (the API's one error shape), or the status line; escaped,
// for it goes to a terminal.
std::string error_message(int status, const std::string& body) {
    try {
        const auto j = nlohmann::json::parse(body);
        return escape_for_terminal(j.at("error").at("message").get<std::string>());
    } catch (const std::exception&) {
        return "HTTP " + std::to_string(status);
    }
}

// A request in flight and when it must be over (Scheduler::watch stops it then).
struct Deadline {
    httplib::Client* client = nullptr;
    Clock::time_point at;
    bool expired = false;
};

class Scheduler {
  public:
    Scheduler(std::string_view scene_text, const Scene& scene, const DistributedOptions& o)
        : text_(scene_text), o_(o) {
        region_ = o.region.value_or(Region{0, 0, scene.image.width, scene.image.height});
        tiles_ = plan_tiles(region_, std::max(1, o.tile_size));
        content_type_ = looks_like_nff(text_) ? "text/x-nff" : "application/json";
        in_flight_.assign(o.servers.size(), 0);
        down_until_.assign(o.servers.size(), Clock::time_point{});
        backoff_.assign(o.servers.size(), 0.0);
        result_.servers.resize(o.servers.size());
        for (std::size_t s = 0; s < o.servers.size(); ++s)
            result_.servers[s].url = o.servers[s];
        for (std::size_t t = 0; t < tiles_.size(); ++t) {
            pending_.push_back({t, 0, std::vector<bool>(o.servers.size(), false)});
        }
        if (o.format == ImageFormat::png) {
            rgb8_ = {region_.width, region_.height,
                     std::vector<std::uint8_t>(static_cast<std::size_t>(region_.width) *
                                               region_.height * 3)};
        } else {
            floats_ = Image(region_.width, region_.height);
        }
    }

    Expected<DistributedResult, DistributedError> run() {
        const auto start = Clock::now();
        start_ = start;
        const int workers = std::max(
            1,
            std::min<int>(o_.parallel > 0 ? o_.parallel : 2 * static_cast<int>(o_.servers.size()),
                          static_cast<int>(tiles_.size())));
        deadlines_.assign(static_cast<std::size_t>(workers), Deadline{});
        std::thread watcher([this] { watch(); });
        std::vector<std::thread> pool;
        for (int w = 0; w < workers; ++w)
            pool.emplace_back([this, w] { work(static_cast<std::size_t>(w)); });
        for (auto& t : pool)
            t.join();
        {
            std::lock_guard lock(mutex_);
            watching_ = false;
        }
        ready_.notify_all();
        watcher.join();
        if (error_) return Unexpected{*error_};
        const auto stitch_start = Clock::now();
        result_.image = o_.format == ImageFormat::png ? encode_png(rgb8_) : encode_pfm(floats_);
        result_.stitch_s += seconds_since(stitch_start);
        result_.tiles = static_cast<int>(tiles_.size());
        result_.wall_s = seconds_since(start);
        return std::move(result_);
    }

  private:
    // A worker: takes the next tile, sends it to the least busy server it has not failed on,
    // puts it back for another server on a retryable failure.
    void work(std::size_t worker) {
        std::map<std::size_t, std::unique_ptr<httplib::Client>> clients;  // kept: keep-alive
        for (;;) {
            Pending p;
            std::size_t server = 0;
            Clock::time_point not_before;
            {
                std::unique_lock lock(mutex_);
                ready_.wait(lock, [&] { return !pending_.empty() || finished_locked(); });
                if (finished_locked()) return;
                p = std::move(pending_.front());
                pending_.pop_front();
                server = pick_server(p);
                not_before = down_until_[server];
                ++in_flight_[server];
                ++active_;
            }
            // Every server this tile may go to is resting after failures: wait for the first
            // to be tried again (with the cancel flag in view).
            while (Clock::now() < not_before && !(o_.cancel && o_.cancel->load())) {
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
            auto& client = clients[server];
            if (!client) client = make_client(o_.servers[server]);
            {
                std::lock_guard lock(mutex_);
                deadlines_[worker] = {client.get(),
                                      Clock::now() + std::chrono::seconds(o_.timeout_s)};
            }
            Attempt a = attempt(*client, tiles_[p.tile]);
            bool expired = false;
            {
                std::lock_guard lock(mutex_);
                expired = deadlines_[worker].expired;
                deadlines_[worker] = Deadline{};
            }
            if (expired) {
                a = Attempt{};
                a.outcome = Attempt::Outcome::retry;
                a.why = "no whole answer within " + std::to_string(o_.timeout_s) + " s";
                client.reset();  // its connection was shut down under it
            }
            double stitch_s = 0;
            if (a.outcome == Attempt::Outcome::done) {
                if (auto why = paste(tiles_[p.tile], a.body, stitch_s)) {
                    a.outcome = Attempt::Outcome::retry;
                    a.why = *why;
                }
            }
            std::lock_guard lock(mutex_);
            --in_flight_[server];
            --active_;
            if (a.outcome == Attempt::Outcome::done) {
                backoff_[server] = 0;
                down_until_[server] = Clock::time_point{};
                ++result_.servers[server].tiles;
                result_.rays += a.rays;
                result_.samples += a.samples;
                result_.trace_s += a.trace_s;
                result_.encode_s += a.encode_s;
                result_.transfer_s += std::max(0.0, a.request_s - a.trace_s - a.encode_s);
                result_.stitch_s += stitch_s;
                ++done_;
                if (o_.on_progress) {
                    o_.on_progress({done_, static_cast<int>(tiles_.size()), result_.rays,
                                    seconds_since(start_)});
                }
            } else {
                ++result_.servers[server].failures;
                if (a.unreachable) {
                    // Rest a server that did not answer: 0.5 s, doubling to 2 s, so that a dead
                    // one is tried now and then rather than given every tile.
                    backoff_[server] =
                        std::min(2.0, backoff_[server] > 0 ? 2 * backoff_[server] : 0.5);
                    down_until_[server] =
                        Clock::now() +
                        std::chrono::milliseconds(static_cast<int>(1000 * backoff_[server]));
                }
                const Region& r = tiles_[p.tile];
                const std::string what = "tile " + std::to_string(r.x) + "," + std::to_string(r.y) +
                                         "," + std::to_string(r.width) + "," +
                                         std::to_string(r.height) + " on " + o_.servers[server] +
                                         ": " + a.why;
                if (a.outcome == Attempt::Outcome::retry && p.attempts < o_.retries) {
                    ++p.attempts;
                    p.failed_on[server] = true;
                    ++result_.retries;
                    result_.retry_log.push_back(what + " (retrying)");
                    pending_.push_front(std::move(p));  // first: a failing tile settles soon
                } else if (!error_) {
                    error_ = DistributedError{a.invalid_scene,
                                              a.outcome == Attempt::Outcome::retry
                                                  ? what + " (no retries left)"
                                                  : "server " + o_.servers[server] + ": " + a.why};
                }
            }
            ready_.notify_all();
        }
    }

    // Stops every request that has outlived its deadline. cpp-httplib's timeouts are per read
    // and write: a server that sends a byte now and then would hold a worker forever.
    void watch() {
        std::unique_lock lock(mutex_);
        while (watching_) {
            const auto now = Clock::now();
            for (Deadline& d : deadlines_) {
                if (d.client != nullptr && !d.expired && now >= d.at) {
                    d.expired = true;
                    stop_request(*d.client);
                }
            }
            ready_.wait_for(lock, std::chrono::milliseconds(20));
        }
    }

    bool finished_locked() const {
        const bool cancelled = o_.cancel && o_.cancel->load();
        if (cancelled && !error_) error_ = DistributedError{false, "cancelled"};
        return error_.has_value() || (pending_.empty() && active_ == 0);
    }

    // The least busy server that is not resting and this tile has not failed on; failing
    // that, any not resting; failing that, the one that rests the least. Of equals, the next
    // after the tile's number, to spread the first tiles.
    std::size_t pick_server(const Pending& p) const {
        const std::size_t n = o_.servers.size();
        const auto now = Clock::now();
        for (int pass = 0; pass < 2; ++pass) {
            std::size_t best = n;
            for (std::size_t k = 0; k < n; ++k) {
                const std::size_t s = (p.tile + k) % n;
                if (down_until_[s] > now || (pass == 0 && p.failed_on[s])) continue;
                if (best == n || in_flight_[s] < in_flight_[best]) best = s;
            }
            if (best < n) return best;
        }
        return static_cast<std::size_t>(std::min_element(down_until_.begin(), down_until_.end()) -
                                        down_until_.begin());
    }

    std::unique_ptr<httplib::Client> make_client(const std::string& url) const {
        auto c = std::make_unique<httplib::Client>(url);
        c->set_connection_timeout(5, 0);
        c->set_read_timeout(o_.timeout_s, 0);
        c->set_write_timeout(60, 0);
        c->set_keep_alive(true);
        // Without it, on a kept connection the body waits for the ACK of the headers, which
        // the server delays (Nagle against delayed ACK): 40 ms a tile.
        c->set_tcp_nodelay(true);
        if (!o_.token.empty()) c->set_bearer_token_auth(o_.token);
        return c;
    }

    Attempt attempt(httplib::Client& client, const Region& r) {
        Attempt a;
        httplib::Request req;
        req.method = "POST";
        req.path = std::string("/v1/render?format=") +
                   (o_.format == ImageFormat::png ? "png" : "pfm") +
                   "&region=" + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
                   std::to_string(r.width) + "," + std::to_string(r.height);
        req.body = std::string(text_);
        req.set_header("Content-Type", content_type_);
        // The body is kept only up to what the answer can be: a tile's file, or an error's
        // JSON. Counted as it arrives and after any Content-Encoding is undone, so that
        // neither a long body nor a small gzip bomb is held in memory.
        int status = 0;
        std::size_t limit = 0;
        std::string refused;  // why the answer was cut off, when it was
        req.response_handler = [&](const httplib::Response& res) {
            status = res.status;
            limit = status == 200 ? max_tile_bytes(o_.format, r.width, r.height) : kMaxErrorBytes;
            // The length on the wire says nothing of the inflated size: that is counted below.
            const std::string length = res.get_header_value("Content-Length");
            const std::string encoding = res.get_header_value("Content-Encoding");
            const unsigned long long declared = std::strtoull(length.c_str(), nullptr, 10);
            if ((encoding.empty() || encoding == "identity") && declared > limit) {
                refused = "an answer of " + std::to_string(declared) +
                          " bytes, more than the tile can be (" + std::to_string(limit) + ")";
                return false;
            }
            a.trace_s = header_ms(res, "X-Render-Ms");
            a.encode_s = header_ms(res, "X-Encode-Ms");
            a.rays = std::strtoull(res.get_header_value("X-Rays").c_str(), nullptr, 10);
            a.samples = std::strtoull(res.get_header_value("X-Samples").c_str(), nullptr, 10);
            return true;
        };
        req.content_receiver = [&](const char* data, std::size_t n, std::uint64_t, std::uint64_t) {
            if (a.body.size() + n > limit) {
                refused = "an answer of more than " + std::to_string(limit) +
                          " bytes (after decompression), more than the tile can be";
                return false;
            }
            a.body.append(data, n);
            return true;
        };
        const auto start = Clock::now();
        const auto res = client.send(req);
        a.request_s = seconds_since(start);
        if (!refused.empty()) {
            a = Attempt{};
            a.outcome = Attempt::Outcome::retry;
            a.why = refused;
            return a;
        }
        if (!res) {
            a.outcome = Attempt::Outcome::retry;
            a.unreachable = true;
            a.why = describe(res.error());
            return a;
        }
        if (status == 200) {
            a.outcome = Attempt::Outcome::done;
            return a;
        }
        a.why = error_message(status, a.body);
        if (status == 401) {
            // Not retried: the servers of one render share their tokens.
            a.outcome = Attempt::Outcome::fatal;
            a.why = o_.token.empty()
                        ? "401: the server needs a token (--token, or TESSERA_TOKEN)"
                        : "401: the server refused the token (--token, or TESSERA_TOKEN)";
            return a;
        }
        // Busy, draining, broken or gone: another server may do it. A refusal of the scene
        // or of the request would be refused everywhere.
        const bool retryable = status == 408 || status == 429 || status >= 500;
        a.outcome = retryable ? Attempt::Outcome::retry : Attempt::Outcome::fatal;
        a.invalid_scene = status == 400 || status == 422;
        return a;
    }

    // Decodes a tile and pastes it into the result (tiles do not overlap: no lock needed for
    // the pixels). Says why not for an answer that is not an image of the tile's size.
    std::optional<std::string> paste(const Region& r, const std::string& body, double& seconds) {
        const auto start = Clock::now();
        bool ok = false;
        // The header first: a small file may claim a huge image, which decoding would allocate.
        if (auto why = check_tile_header(o_.format, body, r.width, r.height)) {
            seconds = seconds_since(start);
            return "an answer that is " + *why;
        }
        if (o_.format == ImageFormat::png) {
            const auto tile = decode_png(body);
            ok = tile && tile->width == r.width && tile->height == r.height;
            for (int y = 0; ok && y < r.height; ++y) {
                std::copy_n(
                    &tile->rgb[static_cast<std::size_t>(y) * r.width * 3], r.width * 3,
                    &rgb8_.rgb[(static_cast<std::size_t>(r.y - region_.y + y) * region_.width +
                                (r.x - region_.x)) *
                               3]);
            }
        } else {
            const auto tile = decode_pfm(body);
            ok = tile && tile->width() == r.width && tile->height() == r.height;
            if (ok) floats_.paste(*tile, r.x - region_.x, r.y - region_.y);
        }
        seconds = seconds_since(start);
        if (!ok) return std::string("an answer that is not an image of the tile's size");
        return std::nullopt;
    }

    std::string_view text_;
    const DistributedOptions& o_;
    Region region_;
    std::vector<Region> tiles_;
    std::string content_type_;
    Rgb8Image rgb8_;
    Image floats_;

    std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<Pending> pending_;
    std::vector<int> in_flight_;
    std::vector<Clock::time_point> down_until_;  // per server: resting until then
    std::vector<double> backoff_;                // per server: the last rest, seconds
    int active_ = 0, done_ = 0;
    mutable std::optional<DistributedError> error_;
    std::vector<Deadline> deadlines_;  // per worker
    bool watching_ = true;
    DistributedResult result_;
    Clock::time_point start_;
};

}  // namespace

Expected<DistributedResult, DistributedError> render_distributed(
    std::string_view scene_text, const Scene& scene, const DistributedOptions& options) {
    if (options.servers.empty()) return Unexpected{DistributedError{false, "no server given"}};
    const Region whole{0, 0, scene.image.width, scene.image.height};
    if (options.region && !options.region->fits_inside(whole.width, whole.height)) {
        return Unexpected{DistributedError{false, "region outside the image"}};
    }
    return Scheduler(scene_text, scene, options).run();
}

}  // namespace tessera::client
