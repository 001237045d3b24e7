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

#include "build_check.h"
#include "multipart_request.h"
#include "scene_info.h"
#include "tessera/client/scene_id.h"
#include "tessera/client/terminal_text.h"
#include "tessera/client/tile_answer.h"
#include "tessera/client/tiling.h"
#include "tessera/image.h"
#include "tessera/nff.h"
#include "tessera/render.h"
#include "tessera/tiles.h"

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

// A tile whose server had forgotten the scene is sent again after an upload without counting
// as a failed attempt, this many times; past them it counts, so that a server that forgets
// every scene at once cannot hold a tile forever.
constexpr int kFreeUploadsPerTile = 2;

// One tile's way through the servers.
struct Pending {
    std::size_t tile = 0;
    int attempts = 0;
    int uploads = 0;              // times its server had forgotten the scene
    std::vector<bool> failed_on;  // per server
};

// What a server has of the scene, as far as this render knows.
struct ServerScene {
    bool known = false;    // it said it has the scene (GET, or PUT)
    bool kept = true;      // false: tiles carry the scene in their body
    bool missing = false;  // it answered a tile with scene_not_found: PUT without asking
    int generation = 0;    // counts its uploads and checks, so a 404 forgets only what it saw
};

// What one attempt came back with.
struct Attempt {
    enum class Outcome { done, retry, fatal, upload } outcome = Outcome::fatal;
    std::string why;  // for retry and fatal
    bool invalid_scene = false;
    bool unreachable = false;  // no answer at all
    double request_s = 0, trace_s = 0, encode_s = 0;
    std::uint64_t rays = 0, samples = 0;
    std::uint64_t sent = 0;  // bytes of the tile's request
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

// The error's code in the API's error shape ("scene_not_found"), or "".
std::string error_code(const std::string& body) {
    try {
        return nlohmann::json::parse(body).at("error").at("code").get<std::string>();
    } catch (const std::exception&) {
        return {};
    }
}

// About what a request costs on the wire: its request line, the headers set here and those
// cpp-httplib adds (Host, Accept, User-Agent, Connection, Content-Length), and its body.
std::uint64_t request_bytes(const httplib::Request& req, const std::string& url) {
    const std::size_t body = req.content_provider_ ? req.content_length_ : req.body.size();
    std::uint64_t n = req.method.size() + 1 + req.path.size() + 11 + body;
    for (const auto& [k, v] : req.headers)
        n += k.size() + 2 + v.size() + 2;
    n += 6 + url.size() + 2 + 13 + 12 + 23 + 24 + 18 + std::to_string(body).size() + 2;
    return n;
}

std::string size_text(int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

// A request in flight and when it must be over (Scheduler::watch stops it then).
struct Deadline {
    httplib::Client* client = nullptr;
    Clock::time_point at;
    bool expired = false;
};

// A short answer (a scene's JSON, or an error's) and the build that sent it.
struct SmallAnswer {
    std::optional<httplib::Error> error;  // no answer at all
    int status = 0;
    std::string body, version, build;
};

class Scheduler {
  public:
    Scheduler(std::string_view scene_text, const SceneFileParts& files, const DistributedOptions& o)
        : text_(scene_text),
          files_(files),
          o_(o),
          builds_(o.allow_mixed_builds),
          upload_locks_(o.servers.size()) {
        content_type_ = looks_like_nff(text_) ? "text/x-nff" : "application/json";
        // With files, every request that carries the scene carries them too, as multipart.
        if (!files_.empty()) multipart_.emplace(text_, content_type_, files_);
        in_flight_.assign(o.servers.size(), 0);
        down_until_.assign(o.servers.size(), Clock::time_point{});
        backoff_.assign(o.servers.size(), 0.0);
        scenes_.assign(o.servers.size(), ServerScene{});
        result_.servers.resize(o.servers.size());
        for (std::size_t s = 0; s < o.servers.size(); ++s)
            result_.servers[s].url = o.servers[s];
    }

    Expected<DistributedResult, DistributedError> run() {
        start_ = Clock::now();
        if (cancelled()) return Unexpected{DistributedError{false, false, "cancelled"}};
        id_ = scene_id(text_, files_);
        result_.scene_id = id_;
        auto info = prepare();
        if (!info) return Unexpected{info.error()};
        if (auto why = plan(*info)) return Unexpected{*why};
        result_.upload_s += seconds_since(start_);
        {
            std::lock_guard lock(mutex_);
            tiles_started_ = true;
        }
        const int workers = std::max(1, std::min<int>(slots(), static_cast<int>(tiles_.size())));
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
        for (const ServerReport& r : result_.servers)
            result_.build_s = std::max(result_.build_s, r.build_s);
        result_.wall_s = seconds_since(start_);
        return std::move(result_);
    }

  private:
    int slots() const {
        return o_.parallel > 0 ? o_.parallel : 2 * static_cast<int>(o_.servers.size());
    }

    bool cancelled() const { return o_.cancel && o_.cancel->load(); }

    // Asks every server at once for the scene and uploads it where it is missing. A server
    // that cannot be reached rests and gets it later, when a tile goes there; with none
    // reached, all are tried again, `retries` times. The servers must agree on the size.
    Expected<SceneInfo, DistributedError> prepare() {
        const std::size_t n = o_.servers.size();
        std::vector<Attempt> failed(n);
        std::vector<char> ok(n, 0);  // not vector<bool>: one thread writes each
        for (int round = 0;; ++round) {
            std::vector<std::thread> threads;
            for (std::size_t s = 0; s < n; ++s) {
                threads.emplace_back([&, s] {
                    const auto client = make_client(o_.servers[s]);
                    int generation = 0;
                    bool kept = true;
                    ok[s] = ensure(s, *client, failed[s], generation, kept) ? 1 : 0;
                });
            }
            for (auto& t : threads)
                t.join();
            for (std::size_t s = 0; s < n; ++s) {
                if (!ok[s] && failed[s].outcome == Attempt::Outcome::fatal) {
                    return Unexpected{
                        DistributedError{failed[s].invalid_scene, false,
                                         "server " + o_.servers[s] + ": " + failed[s].why}};
                }
            }
            if (std::find(ok.begin(), ok.end(), 1) != ok.end()) break;
            if (round >= o_.retries) {
                return Unexpected{DistributedError{
                    false, false, "server " + o_.servers[0] + ": " + failed[0].why}};
            }
            // All resting: the same rests as a failed tile's, 0.5 s doubling to 2 s.
            const auto until = Clock::now() + std::chrono::milliseconds(
                                                  static_cast<int>(500 * std::min(4, 1 << round)));
            while (Clock::now() < until) {
                if (cancelled()) return Unexpected{DistributedError{false, false, "cancelled"}};
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
        }
        std::optional<std::size_t> first;
        for (std::size_t s = 0; s < n; ++s) {
            if (!ok[s]) {
                ++result_.servers[s].failures;
                ++result_.retries;
                if (failed[s].unreachable) rest(s);
                result_.retry_log.push_back("scene on " + o_.servers[s] + ": " + failed[s].why +
                                            " (trying again with its first tile)");
                continue;
            }
            if (!first) {
                first = s;
            } else if (infos_[s].width != infos_[*first].width ||
                       infos_[s].height != infos_[*first].height) {
                return Unexpected{DistributedError{
                    false, false,
                    "the servers disagree on the scene's size: " + o_.servers[*first] + " says " +
                        size_text(infos_[*first].width, infos_[*first].height) + ", " +
                        o_.servers[s] + " says " + size_text(infos_[s].width, infos_[s].height)}};
            }
        }
        return infos_[*first];
    }

    // The region, the tiles and the image to paste them into, once the size is known.
    std::optional<DistributedError> plan(const SceneInfo& info) {
        const int width = info.width, height = info.height;
        size_[0] = width;
        size_[1] = height;
        result_.width = width;
        result_.height = height;
        region_ = Region{0, 0, width, height};
        if (o_.choose_region) {
            auto chosen = o_.choose_region(width, height);
            if (!chosen) return DistributedError{false, true, chosen.error()};
            region_ = chosen->value_or(region_);
        } else if (o_.region) {
            region_ = *o_.region;
        }
        if (!region_.fits_inside(width, height) || region_.width <= 0 || region_.height <= 0) {
            return DistributedError{
                false, true,
                "region " + std::to_string(region_.x) + "," + std::to_string(region_.y) + "," +
                    std::to_string(region_.width) + "," + std::to_string(region_.height) +
                    " outside the " + size_text(width, height) + " image"};
        }
        result_.region = region_;
        const SceneCost cost{region_.width, region_.height, info.samples, info.lights,
                             info.triangles};
        result_.tile_size = o_.tile_size > 0 ? o_.tile_size : auto_tile_size(cost, slots());
        tiles_ = plan_tiles(region_, result_.tile_size);
        for (std::size_t t = 0; t < tiles_.size(); ++t) {
            pending_.push_back({t, 0, 0, std::vector<bool>(o_.servers.size(), false)});
        }
        if (o_.format == ImageFormat::png) {
            rgb8_ = {region_.width, region_.height,
                     std::vector<std::uint8_t>(static_cast<std::size_t>(region_.width) *
                                               region_.height * 3)};
        } else {
            floats_ = Image(region_.width, region_.height);
        }
        return std::nullopt;
    }

    // A worker: takes the next tile, sends it to the least busy server it has not failed on
    // (uploading the scene there first when that server lacks it), puts it back for another
    // server on a retryable failure.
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
            while (Clock::now() < not_before && !cancelled()) {
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
            auto& client = clients[server];
            if (!client) client = make_client(o_.servers[server]);
            {
                std::lock_guard lock(mutex_);
                deadlines_[worker] = {client.get(),
                                      Clock::now() + std::chrono::seconds(o_.timeout_s)};
            }
            Attempt a;
            int generation = 0;
            bool kept = true;
            if (ensure(server, *client, a, generation, kept)) {
                a = attempt(*client, tiles_[p.tile], kept, server);
            }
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
            result_.servers[server].request_bytes += a.sent;
            if (a.outcome == Attempt::Outcome::upload) {
                // The server forgot the scene (evicted, or another replica behind a balancer):
                // upload it again, unless another worker has since the tile was sent.
                ServerScene& sc = scenes_[server];
                if (sc.known && sc.generation == generation) {
                    sc.known = false;
                    sc.missing = true;
                }
                if (p.uploads < kFreeUploadsPerTile) {
                    ++p.uploads;
                    pending_.push_front(std::move(p));
                    ready_.notify_all();
                    continue;
                }
                a.outcome = Attempt::Outcome::retry;
                a.why = "the server forgot the scene again after " +
                        std::to_string(kFreeUploadsPerTile) + " uploads";
            }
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
                if (a.unreachable) rest(server);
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
                    error_ = DistributedError{a.invalid_scene, false,
                                              a.outcome == Attempt::Outcome::retry
                                                  ? what + " (no retries left)"
                                                  : "server " + o_.servers[server] + ": " + a.why};
                }
            }
            ready_.notify_all();
        }
    }

    // Rests a server that did not answer: 0.5 s, doubling to 2 s, so that a dead one is tried
    // now and then rather than given every tile. Under mutex_ once tiles have started.
    void rest(std::size_t server) {
        backoff_[server] = std::min(2.0, backoff_[server] > 0 ? 2 * backoff_[server] : 0.5);
        down_until_[server] =
            Clock::now() + std::chrono::milliseconds(static_cast<int>(1000 * backoff_[server]));
    }

    // Makes sure `server` has the scene: asks it (GET /v1/scenes/{id}) unless a tile has just
    // found it missing, and uploads (PUT) where it lacks it. One upload at a time a server:
    // the workers that find it missing together wait here for the first one's upload.
    bool ensure(std::size_t server, httplib::Client& client, Attempt& failed, int& generation,
                bool& kept) {
        std::lock_guard upload(upload_locks_[server]);
        bool ask = true;
        {
            std::lock_guard lock(mutex_);
            if (scenes_[server].known) {
                generation = scenes_[server].generation;
                kept = scenes_[server].kept;
                return true;
            }
            ask = !scenes_[server].missing;
        }
        const auto start = Clock::now();
        const std::string path = "/v1/scenes/" + id_;
        std::optional<SceneInfo> info;
        if (ask) {
            const SmallAnswer a = exchange(client, server, "GET", path, false);
            if (!answered(a, failed)) return false;
            if (a.status == 200) {
                info = scene_answer(a, server, failed);
                if (!info) return false;
            } else if (a.status != 404) {
                classify_refusal(a.status, a.body, failed);
                return false;
            }
        }
        if (!info) {
            const SmallAnswer a = exchange(client, server, "PUT", path, true);
            if (!answered(a, failed)) return false;
            if (a.status != 200 && a.status != 201) {
                classify_refusal(a.status, a.body, failed);
                if (error_code(a.body) == "scene_hash_mismatch") {
                    failed.invalid_scene = false;
                    failed.why = "the server's SHA-256 of the scene is not ours (" + failed.why +
                                 "): is something between us changing the bytes?";
                }
                return false;
            }
            info = scene_answer(a, server, failed);
            if (!info) return false;
            std::lock_guard lock(mutex_);
            ++result_.servers[server].uploads;
            if (a.status == 201) result_.servers[server].build_s += info->build_ms / 1000;
        }
        std::lock_guard lock(mutex_);
        if (tiles_started_ && (info->width != size_[0] || info->height != size_[1])) {
            failed = Attempt{};
            failed.why = "it now says the scene is " + size_text(info->width, info->height) +
                         ", not the " + size_text(size_[0], size_[1]) + " the servers said first";
            return false;
        }
        if (tiles_started_) result_.upload_s += seconds_since(start);
        ServerScene& sc = scenes_[server];
        sc.known = true;
        sc.missing = false;
        sc.kept = info->kept;
        ++sc.generation;
        infos_[server] = *info;
        generation = sc.generation;
        kept = sc.kept;
        return true;
    }

    // The scene as the request's body, streamed from the text itself: a copy of tens of MB
    // (its pages faulted in) costs more than sending it.
    void attach_scene(httplib::Request& req) const {
        if (multipart_) {
            req.content_length_ = multipart_->size();
            req.content_provider_ = [this](std::size_t offset, std::size_t length,
                                           httplib::DataSink& sink) {
                return multipart_->write(
                    offset, std::min<std::size_t>(length, 1 << 20),
                    [&sink](const char* d, std::size_t n) { return sink.write(d, n); });
            };
            req.set_header("Content-Type", multipart_->content_type());
            return;
        }
        req.content_length_ = text_.size();
        req.content_provider_ = [this](std::size_t offset, std::size_t length,
                                       httplib::DataSink& sink) {
            return sink.write(text_.data() + offset, std::min<std::size_t>(length, 1 << 20));
        };
        req.set_header("Content-Type", content_type_);
    }

    // A GET or PUT of the scene, its answer kept up to kMaxErrorBytes.
    SmallAnswer exchange(httplib::Client& client, std::size_t server, const char* method,
                         const std::string& path, bool with_scene) {
        SmallAnswer a;
        httplib::Request req;
        req.method = method;
        req.path = path;
        if (with_scene) attach_scene(req);
        bool too_long = false;
        req.response_handler = [&](const httplib::Response& res) {
            a.status = res.status;
            a.version = res.get_header_value("X-Tessera-Version");
            a.build = res.get_header_value("X-Tessera-Build");
            return true;
        };
        req.content_receiver = [&](const char* data, std::size_t n, std::uint64_t, std::uint64_t) {
            if (a.body.size() + n > kMaxErrorBytes) {
                too_long = true;
                return false;
            }
            a.body.append(data, n);
            return true;
        };
        const std::uint64_t bytes = request_bytes(req, o_.servers[server]);
        {
            std::lock_guard lock(mutex_);
            (with_scene ? result_.servers[server].upload_bytes
                        : result_.servers[server].request_bytes) += bytes;
        }
        const auto res = client.send(req);
        if (too_long) {
            a.status = 0;
            a.body = "an answer of more than " + std::to_string(kMaxErrorBytes) +
                     " bytes, which the scene's JSON is not";
        } else if (!res) {
            a.error = res.error();
        }
        return a;
    }

    // Whether the request got an answer; what to do when not.
    static bool answered(const SmallAnswer& a, Attempt& failed) {
        failed = Attempt{};
        if (a.error) {
            failed.outcome = Attempt::Outcome::retry;
            failed.unreachable = true;
            failed.why = describe(*a.error);
            return false;
        }
        if (a.status == 0) {
            failed.outcome = Attempt::Outcome::retry;
            failed.why = a.body;
            return false;
        }
        return true;
    }

    // The scene's JSON from a 200 or 201, from the build this render stitches.
    std::optional<SceneInfo> scene_answer(const SmallAnswer& a, std::size_t server,
                                          Attempt& failed) {
        if (auto why = builds_.record(o_.servers[server], a.version, a.build)) {
            failed.outcome = Attempt::Outcome::fatal;
            failed.why = *why;
            return std::nullopt;
        }
        auto info = parse_scene_info(a.body);
        if (!info || info->id != id_) {
            failed.outcome = Attempt::Outcome::retry;
            failed.why = "an answer that is not this scene's JSON";
            return std::nullopt;
        }
        std::lock_guard lock(mutex_);
        if (result_.servers[server].version.empty() && result_.servers[server].build.empty()) {
            result_.servers[server].version = a.version;
            result_.servers[server].build = a.build;
        }
        add_warnings_locked(*info);
        return info;
    }

    // The scene's warnings a server gave, those not given before (by it or another).
    void add_warnings_locked(const SceneInfo& info) {
        for (const SceneWarning& w : info.warnings) {
            const bool known = std::any_of(
                result_.warnings.begin(), result_.warnings.end(),
                [&w](const SceneWarning& k) { return k.path == w.path && k.message == w.message; });
            if (!known) result_.warnings.push_back(w);
        }
        result_.warnings_more = std::max(result_.warnings_more, info.warnings_more);
    }

    // What a refusal (neither 200 nor 201) means: a wrong or missing token, a busy or broken
    // server (another may do it), or a refusal of the scene or request, which every server
    // would give.
    void classify_refusal(int status, const std::string& body, Attempt& a) const {
        a.why = error_message(status, body);
        if (status == 401) {
            // Not retried: the servers of one render share their tokens.
            a.outcome = Attempt::Outcome::fatal;
            a.why = o_.token.empty()
                        ? "401: the server needs a token (--token, or TESSERA_TOKEN)"
                        : "401: the server refused the token (--token, or TESSERA_TOKEN)";
            return;
        }
        const bool retryable = status == 408 || status == 429 || status >= 500;
        a.outcome = retryable ? Attempt::Outcome::retry : Attempt::Outcome::fatal;
        a.invalid_scene = status == 400 || status == 422;
        if (status == 404 || status == 405) {
            a.why += " (does this server keep scenes, PUT /v1/scenes/{id}?)";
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
        if (cancelled && !error_) error_ = DistributedError{false, false, "cancelled"};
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

    // One tile's request: by the scene's id with an empty body where the server keeps the
    // scene, else with the scene as its body.
    Attempt attempt(httplib::Client& client, const Region& r, bool kept, std::size_t server) {
        Attempt a;
        httplib::Request req;
        req.method = "POST";
        req.path = std::string("/v1/render?") + (kept ? "scene=" + id_ + "&" : "") +
                   "format=" + (o_.format == ImageFormat::png ? "png" : "pfm") +
                   "&region=" + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
                   std::to_string(r.width) + "," + std::to_string(r.height);
        if (!kept) attach_scene(req);
        std::string version, build;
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
            version = res.get_header_value("X-Tessera-Version");
            build = res.get_header_value("X-Tessera-Build");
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
        const std::uint64_t sent = request_bytes(req, o_.servers[server]);
        const auto start = Clock::now();
        const auto res = client.send(req);
        a.request_s = seconds_since(start);
        a.sent = sent;
        if (!refused.empty()) {
            a = Attempt{};
            a.sent = sent;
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
            if (auto why = builds_.record(o_.servers[server], version, build)) {
                a.outcome = Attempt::Outcome::fatal;
                a.why = *why;
                return a;
            }
            a.outcome = Attempt::Outcome::done;
            return a;
        }
        if (kept && status == 404 && error_code(a.body) == "scene_not_found") {
            a.outcome = Attempt::Outcome::upload;
            a.why = "scene_not_found";
            return a;
        }
        classify_refusal(status, a.body, a);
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
    const SceneFileParts& files_;
    std::optional<MultipartRequest> multipart_;  // the scene and its files, when it has any
    const DistributedOptions& o_;
    BuildCheck builds_;
    std::string id_;
    Region region_;
    int size_[2] = {0, 0};  // the image's, as the servers said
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
    std::vector<ServerScene> scenes_;            // per server
    std::map<std::size_t, SceneInfo> infos_;     // per server: its last answer of the scene
    std::vector<std::mutex> upload_locks_;       // per server: one upload at a time
    bool tiles_started_ = false;
    int active_ = 0, done_ = 0;
    mutable std::optional<DistributedError> error_;
    std::vector<Deadline> deadlines_;  // per worker
    bool watching_ = true;
    DistributedResult result_;
    Clock::time_point start_;
};

}  // namespace

Expected<DistributedResult, DistributedError> render_distributed(
    std::string_view scene_text, const DistributedOptions& options) {
    return render_distributed(scene_text, {}, options);
}

Expected<DistributedResult, DistributedError> render_distributed(
    std::string_view scene_text, const SceneFileParts& files, const DistributedOptions& options) {
    if (options.servers.empty()) {
        return Unexpected{DistributedError{false, false, "no server given"}};
    }
    for (const auto& [name, bytes] : files) {
        if (auto why = unsendable_part_name(name)) {
            return Unexpected{DistributedError{true, false, "file " + name + ": " + *why}};
        }
    }
    return Scheduler(scene_text, files, options).run();
}

}  // namespace tessera::client
