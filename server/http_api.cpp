#include "http_api.h"

#include <httplib.h>
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>

#include "api_error.h"
#include "bounded_server.h"
#include "connection_probe.h"
#include "events.h"
#include "job_json.h"
#include "jobs.h"
#include "metrics.h"
#include "multipart_body.h"
#include "origin_check.h"
#include "parse_budget.h"
#include "request_checks.h"
#include "scene_cache.h"
#include "stack_trim.h"
#include "tessera/client/scene_id.h"
#include "tessera/huge_pages.h"
#include "tessera/scene_defaults.h"
#include "tessera/version.h"
#include "tokens.h"
#include "warnings_answer.h"
#include "web_assets.h"

namespace tessera::server {

namespace {

using Clock = std::chrono::steady_clock;
using httplib::ContentReader;
using httplib::DataSink;
using httplib::Request;
using httplib::Response;
using HandlerResponse = httplib::Server::HandlerResponse;

// HTTP workers beyond those that renders and event streams can hold (below): what is left
// for everything else (status polls, metrics, health checks) when renders fill every slot.
constexpr int kSpareWorkers = 16;
// How often a waiting /v1/render answer looks at its connection; with the tracer's check
// before every tile row, a client that goes away stops its render well within a second.
constexpr std::chrono::milliseconds kProbeInterval{100};
// How long an event stream waits for news before it looks at its connection again.
constexpr std::chrono::milliseconds kEventWait{250};
// DELETE waits this long for the tracer to stop, so that its answer can say "cancelled".
constexpr std::chrono::seconds kCancelWait{2};
// After the drain's renders: how long answers still being written may take, and how long
// cancelled renders may take to stop.
constexpr std::chrono::seconds kAnswerGrace{5};
constexpr std::chrono::seconds kCancelGrace{10};
constexpr std::chrono::seconds kResultGrace{1};
constexpr int kStreamRetryAfterS = 1;
// How long a body may wait for its share of the parse budget (a largest body takes about 9 s
// to read into a scene on this project's machine) before it is refused 503.
constexpr std::chrono::seconds kParseWait{30};
// Bodies from this size on give the memory of their parse back to the system at once.
constexpr std::size_t kTrimAfterBytes = 1 << 20;
// The first bytes of every body are read without a share of the budget, so that small
// scenes are never held up by large ones (with every worker reading: about 6 MB in all).
constexpr std::size_t kFreeBodyBytes = 64 << 10;
// A body of unknown size (chunked, or inflated from gzip) grows its share by this much.
constexpr std::size_t kBodyShareStep = 1 << 20;
// Job image answers made or written at once (each may hold one encoded image, up to about
// 48 MB for a 2000x2000 PFM, until its client has read it or --request-timeout-s ran out);
// beyond it, 503 busy with Retry-After.
constexpr int kMaxImageAnswers = 8;
constexpr int kImageRetryAfterS = 1;

// ---- Routes ----

// A route of the API: its pattern (the label of its metrics), the methods it takes, and
// those of them that start a render or a World build (and so count against the render slots).
struct Route {
    std::string_view pattern;
    std::string_view allow;
    std::string_view renders;
};

constexpr Route kHealthz{"/healthz", "GET, HEAD"};
constexpr Route kReadyz{"/readyz", "GET, HEAD"};
constexpr Route kMetrics{"/metrics", "GET, HEAD"};
constexpr Route kExamples{"/v1/examples", "GET, HEAD"};
constexpr Route kSceneDefaults{"/v1/scene-defaults", "GET, HEAD"};
constexpr Route kSpeedAccuracy{"/v1/charts/speed-accuracy", "GET, HEAD"};
constexpr Route kRender{"/v1/render", "POST", "POST"};
constexpr Route kJobs{"/v1/jobs", "POST", "POST"};
constexpr Route kScenes{"/v1/scenes", "POST", "POST"};
constexpr Route kScene{"/v1/scenes/{id}", "GET, HEAD, PUT, DELETE", "PUT"};
constexpr Route kJob{"/v1/jobs/{id}", "GET, HEAD, DELETE"};
constexpr Route kJobImage{"/v1/jobs/{id}/image", "GET, HEAD"};
constexpr Route kJobEvents{"/v1/jobs/{id}/events", "GET"};

// The files of the web page ("/", "/app.js", ...): one route each, named by its path.
const std::vector<Route>& web_routes() {
    static const std::vector<Route> routes = [] {
        std::vector<Route> all;
        for (const WebAsset& asset : web_assets())
            all.push_back({asset.path, "GET, HEAD"});
        return all;
    }();
    return routes;
}

// The route a path belongs to, whatever the method; nothing for an unknown path.
const Route* match_route(std::string_view path) {
    for (const Route* r : {&kHealthz, &kReadyz, &kMetrics, &kExamples, &kSceneDefaults,
                           &kSpeedAccuracy, &kRender, &kJobs, &kScenes}) {
        if (path == r->pattern) return r;
    }
    for (const Route& r : web_routes()) {
        if (path == r.pattern) return &r;
    }
    constexpr std::string_view scenes = "/v1/scenes/";
    if (path.starts_with(scenes)) {
        const std::string_view id = path.substr(scenes.size());
        return id.empty() || id.find('/') != std::string_view::npos ? nullptr : &kScene;
    }
    constexpr std::string_view jobs = "/v1/jobs/";
    if (!path.starts_with(jobs)) return nullptr;
    const std::string_view rest = path.substr(jobs.size());
    const std::size_t slash = rest.find('/');
    if (slash == 0 || rest.empty()) return nullptr;
    if (slash == std::string_view::npos) return &kJob;
    const std::string_view tail = rest.substr(slash);
    if (tail == "/image") return &kJobImage;
    if (tail == "/events") return &kJobEvents;
    return nullptr;
}

// `method` is in the list ("GET, HEAD").
bool listed(std::string_view list, std::string_view method) {
    while (!list.empty()) {
        const std::size_t comma = std::min(list.find(','), list.size());
        if (list.substr(0, comma) == method) return true;
        list.remove_prefix(std::min(comma + 2, list.size()));  // ", "
    }
    return false;
}

bool allows(const Route& route, std::string_view method) {
    return listed(route.allow, method);
}

// ---- What one request carries from its first handler to the logger ----

// cpp-httplib runs a request from its headers to the logger on one worker thread, so this
// thread's record is that request's.
struct RequestTrace {
    bool open = false;
    Clock::time_point start;
    std::uint64_t streamed = 0;  // bytes an event stream wrote (its body is not in res.body)
    bool body_read = false;      // the handler read the request's body to its end
    std::string owner;           // the digest of its valid token (its jobs' owner); "" when none
    std::string fingerprint;     // the access log's name of its token; "" without --token-file
};
thread_local RequestTrace t_trace;

// The request has a body (which, unless a handler read it, is still on the connection).
bool has_body(const Request& req) {
    if (req.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos) {
        return true;
    }
    const std::string length = req.get_header_value("Content-Length");
    return !length.empty() && length != "0";
}

ConnectionProbe probe_for(const Request& req) {
    return ConnectionProbe::find(req.remote_addr, req.remote_port, req.local_addr, req.local_port);
}

// How long a connection whose request body was left unread is drained before it is closed.
constexpr std::chrono::milliseconds kLinger{1000};

// The page's policy: its own scripts, styles and requests only; images also from the blob:
// URLs the page makes of rendered PNGs. No inline script or style, no plug-ins, no framing.
constexpr std::string_view kPagePolicy =
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'";

// cpp-httplib takes routes as regular expressions; a file's path is matched literally.
std::string literal_pattern(std::string_view path) {
    std::string pattern;
    for (const char c : path) {
        if (std::string_view(".+*?()[]{}|^$\\").find(c) != std::string_view::npos) pattern += '\\';
        pattern += c;
    }
    return pattern;
}

// If-None-Match names this ETag (or is "*"): the browser's copy is current.
bool etag_matches(const Request& req, std::string_view etag) {
    const std::string wanted = req.get_header_value("If-None-Match");
    return wanted == "*" || wanted.find(etag) != std::string::npos;
}

// The scene format's defaults (GET /v1/scene-defaults), made once from the library; their ETag
// is a hash of the text, so a page revalidates them cheaply and sees a new server's at once.
struct SceneDefaults {
    std::string json;
    std::string etag;
};

const SceneDefaults& scene_defaults() {
    static const SceneDefaults defaults = [] {
        std::string json = scene_defaults_json();
        char etag[24];
        std::snprintf(etag, sizeof etag, "\"%016zx\"", std::hash<std::string>{}(json));
        return SceneDefaults{std::move(json), etag};
    }();
    return defaults;
}

}  // namespace

struct HttpApi::Impl {
    Impl(ServerOptions o, Examples e, Charts c, AccessLog::Sink sink)
        : options(std::move(o)),
          examples(std::move(e)),
          charts(std::move(c)),
          log(std::move(sink)),
          jobs(JobSettings{options.max_concurrent, options.max_queue, options.threads,
                           options.render_timeout_s, options.max_jobs, options.job_ttl_s},
               metrics),
          http(RequestBounds{.read_time = std::chrono::seconds(options.request_timeout_s),
                             .write_time = std::chrono::seconds(options.request_timeout_s)}) {
        configure();
        add_routes();
    }

    void configure();
    void add_routes();

    // Route, method, declared size and (for a render) a free slot: what can be refused
    // before the body is read, both on `Expect: 100-continue` and before routing.
    std::optional<ApiError> precheck(const Request& req) const;
    // Host, ranges, Origin and token: who may ask anything at all, before the route's checks.
    std::optional<ApiError> gate(const Request& req) const;
    void open_trace();

    // Handlers: each parses, calls, writes; errors go through write_error().
    void render(const Request& req, Response& res, const ContentReader& reader);
    // PUT /v1/scenes/ID (`id` from the URL) and POST /v1/scenes (`id` empty: the body's hash).
    void upload_scene(const Request& req, Response& res, const ContentReader& reader,
                      std::string id);
    // GET and HEAD /v1/scenes/ID (its JSON), or DELETE (`forget` it).
    void scene_entry(const Request& req, Response& res, bool forget);
    void submit_job(const Request& req, Response& res, const ContentReader& reader);
    void job_status(const Request& req, Response& res);
    void job_image(const Request& req, Response& res);
    void job_events(const Request& req, Response& res);
    void cancel_job(const Request& req, Response& res);
    void readyz(Response& res) const;
    void web_file(const Request& req, Response& res, const WebAsset& asset) const;
    void speed_accuracy(Response& res) const;
    void scene_defaults_answer(const Request& req, Response& res) const;
    void metrics_text(Response& res);

    Expected<RenderRequest, ApiError> read_render_request(const Request& req,
                                                          const ContentReader& reader);
    // Parses, checks and builds an uploaded scene: what SceneCache::upload runs once.
    Expected<std::shared_ptr<const KeptScene>, ApiError> build_scene(const std::string& id,
                                                                     const SceneBody& body);
    Expected<std::shared_ptr<Job>, ApiError> find_job(const Request& req);

    const ServerOptions options;
    const Examples examples;
    const Charts charts;
    AccessLog log;
    Metrics metrics;
    JobManager jobs;
    SceneCache scenes{options.scene_cache_bytes};
    mutable ParseBudget parse_budget{options.limits.max_body_bytes};  // bodies parsed at once
    std::atomic<int> streams{0};                                      // event streams open
    std::atomic<int> image_answers{0};  // job image answers being made or written
    std::atomic<int> open_requests{0};  // requests between their headers and the logger
    std::atomic<bool> draining{false};
    // The tokens of --token-file (nothing: none needed), replaced whole on SIGHUP.
    mutable std::mutex tokens_mutex;
    std::shared_ptr<const TokenSet> tokens;
    const bool loopback = is_loopback_address(options.host);
    BoundedServer http;
    std::thread listener;
    std::once_flag stopped;
};

// ---- Set-up ----

void HttpApi::Impl::configure() {
    // Every render or stream that waits holds a worker; with these many workers some are
    // always left for short requests, however full the render slots and streams are.
    const int workers =
        options.max_concurrent + options.max_queue + options.max_streams + kSpareWorkers;
    http.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
    // A backstop: the checks before the body refuse larger bodies first.
    http.set_payload_max_length(options.limits.max_body_bytes);
    // Small answers go out at once rather than waiting for an ACK (Nagle): headers and body
    // are written separately.
    http.set_tcp_nodelay(true);
    http.set_keep_alive_max_count(100);
    // Which renderer answers, on every answer (errors included): a client stitching tiles from
    // several servers refuses to mix builds that could draw different bytes.
    http.set_default_headers({{"X-Content-Type-Options", "nosniff"},
                              {"X-Tessera-Version", std::string(tessera::version())},
                              {"X-Tessera-Build", std::string(tessera::build())}});

    http.set_expect_100_continue_handler([this](const Request& req, Response& res) {
        open_trace();
        std::optional<ApiError> refused = gate(req);
        if (!refused) refused = precheck(req);
        if (refused) {
            write_error(res, *refused);
            return refused->status;
        }
        return 100;
    });
    http.set_pre_routing_handler([this](const Request& req, Response& res) {
        open_trace();
        // Only POST handlers and the PUT of a scene read bodies; the connection of any other
        // request that came with one is ended after the answer (see the logger), and the
        // answer says so.
        const bool reads_body =
            req.method == "POST" || (req.method == "PUT" && match_route(req.path) == &kScene);
        if (!reads_body && has_body(req)) res.set_header("Connection", "close");
        if (const auto refused = gate(req)) {
            write_error(res, *refused);
            return HandlerResponse::Handled;
        }
        if (req.method == "OPTIONS") {
            if (const Route* route = match_route(req.path)) {
                res.status = 204;
                res.set_header("Allow", std::string(route->allow) + ", OPTIONS");
                return HandlerResponse::Handled;
            }
        }
        if (const auto refused = precheck(req)) {
            write_error(res, *refused);
            return HandlerResponse::Handled;
        }
        return HandlerResponse::Unhandled;
    });
    // Statuses cpp-httplib answers by itself (a request it cannot parse, a URI too long...)
    // get the same error body as ours. Always "Handled", even when a handler wrote the body,
    // because only then does this version compute the answer's Content-Length.
    http.set_error_handler(
        httplib::Server::HandlerWithResponse([this](const Request& req, Response& res) {
            // A request that broke the bounds of BoundedServer fails its read, which this
            // version answers 400: say what happened, and end the connection.
            const bool broken = BoundedServer::timed_out() || BoundedServer::headers_too_large();
            // A Range cpp-httplib could not parse (416) cost the same deep parse.
            if (req.get_header_value("Range").size() > kDeepParseBytes) release_unused_stack();
            if (BoundedServer::timed_out()) {
                write_error(res, request_timeout(options.request_timeout_s));
            } else if (BoundedServer::headers_too_large()) {
                write_error(res, server::headers_too_large(http.bounds().header_bytes));
            } else if (res.body.empty() && !res.content_provider_) {
                write_error(res, library_status(res.status));
            }
            if (broken) res.set_header("Connection", "close");
            // A refusal before the body was read ends the connection (see the logger).
            if (has_body(req) && !t_trace.body_read && !res.has_header("Connection")) {
                res.set_header("Connection", "close");
            }
            return HandlerResponse::Handled;
        }));
    http.set_exception_handler([](const Request&, Response& res, std::exception_ptr error) {
        try {
            std::rethrow_exception(error);
        } catch (const std::bad_alloc&) {
            write_error(res, out_of_memory());
        } catch (const std::exception& e) {
            write_error(res, internal(e.what()));  // logged with an id; the client gets the id
        } catch (...) {
            write_error(res, internal("unknown exception"));
        }
    });
    http.set_logger([this](const Request& req, const Response& res) {
        double ms = 0;
        std::uint64_t bytes = !res.body.empty() ? res.body.size() : res.content_length_;
        // The logger runs once the answer is written: the moment to end a connection whose
        // request body is still unread.
        if (has_body(req) && !t_trace.body_read) probe_for(req).end_unread(kLinger);
        const std::string fingerprint = std::move(t_trace.fingerprint);
        if (t_trace.open) {
            ms = std::chrono::duration<double, std::milli>(Clock::now() - t_trace.start).count();
            if (bytes == 0) bytes = t_trace.streamed;
            t_trace = RequestTrace{};
            --open_requests;
        }
        log.write({req.remote_addr, req.method, req.target, res.status, bytes, ms, fingerprint});
        const Route* route = match_route(req.path);
        metrics.count_request(route ? route->pattern : "unmatched", res.status);
    });
}

void HttpApi::Impl::open_trace() {
    BoundedServer::headers_done();
    if (t_trace.open) return;  // Expect: 100-continue opened it already
    t_trace = RequestTrace{true, Clock::now(), 0};
    ++open_requests;
}

std::optional<ApiError> HttpApi::Impl::gate(const Request& req) const {
    if (loopback) {
        if (auto refused = check_host(req.get_header_value("Host"), options.allowed_hosts))
            return refused;
    }
    if (req.get_header_value("Range").size() > kDeepParseBytes) release_unused_stack();
    // cpp-httplib would build a multipart answer of every range, even of an error body, so
    // the ranges are dropped from the request before the refusal is written.
    if (req.ranges.size() > 1) {
        const std::size_t count = req.ranges.size();
        const_cast<Request&>(req).ranges.clear();  // the Request object itself is not const
        return multiple_ranges(count);
    }
    if (auto refused =
            check_origin(req.method, req.get_header_value("Origin"),
                         req.get_header_value("Sec-Fetch-Site"), req.get_header_value("Host"))) {
        return refused;
    }
    std::shared_ptr<const TokenSet> current;
    {
        const std::lock_guard lock(tokens_mutex);
        current = tokens;
    }
    if (!current) return std::nullopt;
    const std::string authorization = req.get_header_value("Authorization");
    const std::optional<TokenIdentity> who = current->check(authorization);
    t_trace.owner = who ? who->owner : std::string();
    t_trace.fingerprint = who ? who->fingerprint : std::string("-");
    if (who) return std::nullopt;
    // Probes and the page's own files are open: the page asks for the token on its first 401.
    const Route* route = match_route(req.path);
    const auto is_page_file = [route] {
        for (const Route& r : web_routes()) {
            if (route == &r) return true;
        }
        return false;
    };
    const bool open = route == &kHealthz || route == &kReadyz ||
                      (route == &kMetrics && options.metrics_public) || is_page_file();
    if (open) return std::nullopt;
    return unauthorized(!authorization.empty());
}

std::optional<ApiError> HttpApi::Impl::precheck(const Request& req) const {
    const Route* route = match_route(req.path);
    if (!route) return not_found("no route " + req.path + " (see docs/http-api.md)");
    if (!allows(*route, req.method)) {
        return method_not_allowed(req.method, req.path, std::string(route->allow));
    }
    // Two lengths, or a length and chunked, are how requests are smuggled past a proxy that
    // reads the other one (RFC 9112 6.3): refused, whichever this server would have taken.
    if (req.get_header_value_count("Content-Length") > 1) {
        return bad_request("Content-Length given more than once");
    }
    if (req.has_header("Content-Length") && req.has_header("Transfer-Encoding")) {
        return bad_request("both Content-Length and Transfer-Encoding: send one");
    }
    if (auto refused = check_content_length(req.get_header_value("Content-Length"),
                                            options.limits.max_body_bytes)) {
        return refused;
    }
    if (listed(route->renders, req.method)) {
        if (auto refused = check_query_text(req.target)) return refused;
        if (auto refused = check_codings(req.get_header_value("Content-Encoding"),
                                         req.get_header_value("Transfer-Encoding"))) {
            return refused;
        }
        return jobs.admission();
    }
    return std::nullopt;
}

void HttpApi::Impl::add_routes() {
    // The web page: its files are in the binary (web_assets.h).
    for (const WebAsset& asset : web_assets()) {
        http.Get(literal_pattern(asset.path),
                 [this, &asset](const Request& req, Response& res) { web_file(req, res, asset); });
    }
    http.Get("/healthz", [](const Request&, Response& res) {
        const nlohmann::json health = {
            {"status", "ok"}, {"version", tessera::version()}, {"build", tessera::build()}};
        res.set_content(json_text(health) + "\n", "application/json");
    });
    http.Get("/readyz", [this](const Request&, Response& res) { readyz(res); });
    http.Get("/metrics", [this](const Request&, Response& res) { metrics_text(res); });
    http.Get("/v1/examples", [this](const Request&, Response& res) {
        res.set_content(examples.json, "application/json");
    });
    http.Get("/v1/scene-defaults",
             [this](const Request& req, Response& res) { scene_defaults_answer(req, res); });
    http.Get("/v1/charts/speed-accuracy",
             [this](const Request&, Response& res) { speed_accuracy(res); });
    // Bodies are read through a ContentReader: this version would otherwise read any body,
    // whatever its size, before the handler runs, and parse a form-encoded one (curl -d's
    // default type) into query parameters.
    http.Post("/v1/render", [this](const Request& req, Response& res, const ContentReader& r) {
        render(req, res, r);
    });
    http.Post("/v1/jobs", [this](const Request& req, Response& res, const ContentReader& r) {
        submit_job(req, res, r);
    });
    http.Post("/v1/scenes", [this](const Request& req, Response& res, const ContentReader& r) {
        upload_scene(req, res, r, {});
    });
    http.Put(R"(/v1/scenes/([^/]+))",
             [this](const Request& req, Response& res, const ContentReader& r) {
                 upload_scene(req, res, r, req.matches[1].str());
             });
    http.Get(R"(/v1/scenes/([^/]+))",
             [this](const Request& req, Response& res) { scene_entry(req, res, false); });
    http.Delete(R"(/v1/scenes/([^/]+))",
                [this](const Request& req, Response& res, const ContentReader&) {
                    scene_entry(req, res, true);
                });
    http.Get(R"(/v1/jobs/([^/]+))",
             [this](const Request& req, Response& res) { job_status(req, res); });
    // A DELETE body is never read (a ContentReader left unused).
    http.Delete(R"(/v1/jobs/([^/]+))", [this](const Request& req, Response& res,
                                              const ContentReader&) { cancel_job(req, res); });
    http.Get(R"(/v1/jobs/([^/]+)/image)",
             [this](const Request& req, Response& res) { job_image(req, res); });
    http.Get(R"(/v1/jobs/([^/]+)/events)",
             [this](const Request& req, Response& res) { job_events(req, res); });
}

// ---- Handlers ----

namespace {

// The body, read up to the limit, its bytes taken from `share` (of the body budget) as they
// arrive: the scene itself, or a multipart body's scene and files (multipart_body.h), the
// limit applying to all of its parts together. A plain (not multipart) body is also fed to
// `hasher` as it arrives. A request without Content-Length or chunked encoding has no body
// (RFC 9112); this version would otherwise wait for the connection to close.
Expected<SceneBody, ApiError> read_body(const Request& req, const ContentReader& reader,
                                        std::uint64_t limit, int timeout_s,
                                        ParseBudget::Share& share,
                                        client::TextIdHasher* hasher = nullptr) {
    const std::string encoding = req.get_header_value("Transfer-Encoding");
    const bool chunked = encoding.find("chunked") != std::string::npos;
    if (!has_body(req)) {
        t_trace.body_read = true;
        return SceneBody{};
    }
    const bool multipart = req.is_multipart_form_data();
    SceneBody body;
    body.content_type = req.get_header_value("Content-Type");
    MultipartCollector parts;
    // The size the body will have, when it says so: its share is then taken at once.
    std::size_t expected = 0;
    if (!chunked && !req.has_header("Content-Encoding")) {
        // Already checked against the limit before routing.
        const std::string length = req.get_header_value("Content-Length");
        std::from_chars(length.data(), length.data() + length.size(), expected);
        expected = std::min<std::size_t>(expected, limit);
    }
    // Waiting for the budget takes at most half of what is left of the request's own time to
    // arrive: the other half is for reading the rest of a refused body, so that its 503 is
    // seen.
    const auto now = Clock::now();
    const auto wait_until =
        now + std::min<Clock::duration>(kParseWait, (BoundedServer::read_deadline() - now) / 2);
    bool over = false;
    bool refused = false;
    std::size_t received = 0;
    std::size_t held = 0;  // bytes kept, of all parts
    const auto take = [&](const char* data, std::size_t length) {
        // Counted after decompression too (Content-Encoding: gzip), so a small compressed
        // body cannot unpack into a huge one.
        received += length;
        if (received > limit) {
            over = true;
            return false;
        }
        // A body refused its share is read to its end and dropped, so that its client, still
        // sending, gets the 503 rather than a reset connection.
        if (refused) return true;
        const std::size_t total = held + length;
        if (total > kFreeBodyBytes + share.bytes()) {
            const std::size_t want =
                std::max({total, expected, held + kBodyShareStep}) - kFreeBodyBytes;
            if (!share.grow_to(std::min<std::size_t>(want, limit), wait_until)) {
                refused = true;
                std::string().swap(body.scene);
                parts.drop();
                return true;
            }
            // In huge pages: a large scene's 4 KiB page faults cost more than its parse.
            if (!multipart && expected > 0 && body.scene.capacity() < expected) {
                reserve_huge(body.scene, expected);
            }
        }
        held = total;
        if (multipart) return parts.append(data, length);
        body.scene.append(data, length);
        if (hasher) hasher->add({data, length});
        return true;
    };
    const bool ok = multipart
                        ? reader(
                              [&](const httplib::MultipartFormData& part) {
                                  return parts.begin(part.name, part.filename, part.content_type);
                              },
                              take)
                        : reader(take);
    if (over) return Unexpected{body_too_large(0, limit)};
    if (!ok && BoundedServer::timed_out()) return Unexpected{request_timeout(timeout_s)};
    if (!ok && parts.error()) return Unexpected{*parts.error()};
    if (!ok && multipart) {
        return Unexpected{bad_request(
            "the multipart/form-data body could not be read to its end (its boundary, or a "
            "part's headers: see docs/http-api.md \"Files\")")};
    }
    if (!ok) return Unexpected{bad_request("the body could not be read to its end")};
    t_trace.body_read = true;
    if (refused) return Unexpected{bodies_busy(1)};
    if (multipart) return std::move(parts).finish();
    return body;
}

void set_stats_headers(Response& res, const RenderStats& stats, double encode_ms) {
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.3f", stats.ms);
    res.set_header("X-Render-Ms", ms);
    std::snprintf(ms, sizeof ms, "%.3f", encode_ms);
    res.set_header("X-Encode-Ms", ms);
    res.set_header("X-Rays", std::to_string(stats.rays()));
    res.set_header("X-Samples", std::to_string(stats.samples));
}

// The image as the answer, streamed from the shared bytes (no copy into the body); `hold`
// lives as long as the answer.
void write_image(Response& res, const JobImage& image, std::shared_ptr<void> hold = nullptr) {
    res.status = 200;
    res.set_header("Cache-Control", "no-store");
    if (image.status.stats) set_stats_headers(res, *image.status.stats, image.status.encode_ms);
    if (image.status.warnings && !image.status.warnings->empty()) {
        res.set_header(std::string(kWarningsHeader), warnings_header(*image.status.warnings));
    }
    const auto bytes = image.bytes;
    res.set_content_provider(bytes->size(), std::string(image_media_type(image.status.format)),
                             [bytes, hold](std::size_t offset, std::size_t length, DataSink& sink) {
                                 const std::size_t n = std::min<std::size_t>(length, 1 << 16);
                                 return sink.write(
                                     reinterpret_cast<const char*>(bytes->data()) + offset, n);
                             });
}

void write_json(Response& res, int status, const nlohmann::json& body) {
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(json_text(body) + "\n", "application/json");
}

}  // namespace

Expected<RenderRequest, ApiError> HttpApi::Impl::read_render_request(const Request& req,
                                                                     const ContentReader& reader) {
    auto query = parse_render_query(req.params);
    if (!query) return Unexpected{query.error()};
    if (!query->scene.empty()) {
        // A kept scene: no body, and the checks against what was kept of it.
        if (has_body(req)) return Unexpected{scene_and_body(query->scene)};
        const auto kept = scenes.find(query->scene, t_trace.owner);
        if (!kept) return Unexpected{scene_not_found(query->scene)};
        return check_kept_render_request(std::move(query).value(), kept->world, kept->cost,
                                         kept->transfer, options.limits, kept->warnings);
    }
    // The share taken while reading is kept through the parse, grown to the whole body (the
    // bytes read without a share included).
    ParseBudget::Share share = parse_budget.empty_share();
    auto body =
        read_body(req, reader, options.limits.max_body_bytes, options.request_timeout_s, share);
    if (!body) return Unexpected{body.error()};
    if (!share.grow_to(body->size(), Clock::now() + kParseWait)) {
        return Unexpected{bodies_busy(1)};
    }
    auto checked = check_render_request(std::move(query).value(), body->scene, body->content_type,
                                        options.limits, options.threads, body->files);
    if (checked) metrics.count_scene_warnings(checked->warnings.size());
    // The JSON tree is freed by now, but glibc keeps the pages of its many small blocks in
    // this thread's arena: without a trim, every worker that once read a large scene would
    // keep that peak resident, and the budget would bound nothing.
    if (body->size() >= kTrimAfterBytes) ::malloc_trim(0);
    return checked;
}

Expected<std::shared_ptr<const KeptScene>, ApiError> HttpApi::Impl::build_scene(
    const std::string& id, const SceneBody& body) {
    auto scene = parse_scene_body(body.scene, body.content_type, options.threads, body.files);
    if (!scene) return Unexpected{scene.error()};
    if (auto refused = check_scene_limits(scene->scene(), options.limits)) {
        return Unexpected{*refused};
    }
    const RenderSettings& render = scene->scene().render;
    auto kept = std::make_shared<KeptScene>();
    kept->id = id;
    kept->cost = scene_cost(scene->scene());
    kept->transfer = render.transfer;
    kept->samples = render.adaptive ? render.adaptive->max_samples : render.samples;
    kept->lights = scene->scene().lights.size();
    kept->warnings = scene->scene().warnings;
    metrics.count_scene_warnings(kept->warnings.size());
    auto world = jobs.build_world(*scene);
    if (!world) return Unexpected{world.error()};
    kept->world = std::move(world).value();
    return std::shared_ptr<const KeptScene>(std::move(kept));
}

void HttpApi::Impl::upload_scene(const Request& req, Response& res, const ContentReader& reader,
                                 std::string id) {
    if (!req.params.empty()) {
        return write_error(res, bad_request("an upload takes no query parameters"));
    }
    if (!id.empty() && !is_scene_id(id)) return write_error(res, bad_scene_id(id));
    ParseBudget::Share share = parse_budget.empty_share();
    client::TextIdHasher hasher;  // the id of a plain body, hashed as it arrives
    auto body = read_body(req, reader, options.limits.max_body_bytes, options.request_timeout_s,
                          share, &hasher);
    if (!body) return write_error(res, body.error());
    if (!share.grow_to(body->size(), Clock::now() + kParseWait)) {
        return write_error(res, bodies_busy(1));
    }
    const std::string computed =
        req.is_multipart_form_data() ? scene_id_of(body->scene, body->files) : hasher.id();
    if (id.empty()) id = computed;
    if (id != computed) return write_error(res, scene_hash_mismatch(id, computed));
    auto uploaded = scenes.upload(id, t_trace.owner, [&] { return build_scene(id, *body); });
    if (body->size() >= kTrimAfterBytes) ::malloc_trim(0);  // see read_render_request
    if (!uploaded) return write_error(res, uploaded.error());
    res.set_header("Location", "/v1/scenes/" + id);
    write_json(res, uploaded->created ? 201 : 200,
               kept_scene_json(*uploaded->scene, uploaded->kept));
}

void HttpApi::Impl::scene_entry(const Request& req, Response& res, bool forget) {
    const std::string id = req.matches[1].str();
    if (!is_scene_id(id)) return write_error(res, bad_scene_id(id));
    const auto scene = forget ? scenes.forget(id, t_trace.owner) : scenes.find(id, t_trace.owner);
    if (!scene) return write_error(res, scene_not_found(id));
    write_json(res, 200, kept_scene_json(*scene, !forget));
}

void HttpApi::Impl::render(const Request& req, Response& res, const ContentReader& reader) {
    auto request = read_render_request(req, reader);
    if (!request) return write_error(res, request.error());
    request->owner = t_trace.owner;
    auto started = jobs.start(std::move(request).value(), /*keep=*/false);
    if (!started) return write_error(res, started.error());
    const std::shared_ptr<Job> job = *started;

    // The render runs on the render pool; this worker only waits for it, watching its client.
    const ConnectionProbe probe = probe_for(req);
    while (!job->wait_ended(kProbeInterval)) {
        if (probe.peer_gone()) job->stop(StopReason::disconnect);
    }
    const JobImage image = job->image();
    if (image.status.state == JobState::done) return write_image(res, image);
    write_error(res, image.status.error.value_or(client_closed()));
}

void HttpApi::Impl::submit_job(const Request& req, Response& res, const ContentReader& reader) {
    auto request = read_render_request(req, reader);
    if (!request) return write_error(res, request.error());
    request->owner = t_trace.owner;
    auto started = jobs.start(std::move(request).value(), /*keep=*/true);
    if (!started) return write_error(res, started.error());
    const std::shared_ptr<Job> job = *started;
    const std::string url = "/v1/jobs/" + job->id();
    res.set_header("Location", url);
    const JobStatus status = job->status();
    nlohmann::json answer = {{"id", job->id()},
                             {"status", url},
                             {"image", url + "/image"},
                             {"events", url + "/events"},
                             {"state", state_name(status.state)}};
    add_warnings(answer, status.warnings ? *status.warnings : std::vector<SceneWarning>{});
    write_json(res, 202, answer);
}

Expected<std::shared_ptr<Job>, ApiError> HttpApi::Impl::find_job(const Request& req) {
    const std::string id = req.matches.size() > 1 ? req.matches[1].str() : std::string();
    // Another token's job is answered exactly as one that does not exist: ids cannot be probed.
    if (auto job = jobs.find(id); job && job->owner() == t_trace.owner) return job;
    return Unexpected{
        not_found("no job " + id + " (never submitted, or finished and forgotten since)")};
}

void HttpApi::Impl::job_status(const Request& req, Response& res) {
    const auto job = find_job(req);
    if (!job) return write_error(res, job.error());
    write_json(res, 200, status_json((*job)->status(), (*job)->id()));
}

void HttpApi::Impl::job_image(const Request& req, Response& res) {
    const auto job = find_job(req);
    if (!job) return write_error(res, job.error());
    // Counted from before the encode to the end of the answer's writing (or its time limit).
    if (image_answers.fetch_add(1) >= kMaxImageAnswers) {
        --image_answers;
        return write_error(res, too_many_images(kMaxImageAnswers, kImageRetryAfterS));
    }
    const auto slot = std::shared_ptr<void>(nullptr, [this](void*) { --image_answers; });
    const JobImage image = (*job)->image();
    write_image(res, image, slot);
    res.set_header("X-Job-State", std::string(state_name(image.status.state)));
    res.set_header("X-Tiles-Done", std::to_string(image.status.tiles_done));
    res.set_header("X-Tiles-Total", std::to_string(image.status.tiles_total));
}

void HttpApi::Impl::cancel_job(const Request& req, Response& res) {
    const auto job = find_job(req);
    if (!job) return write_error(res, job.error());
    (*job)->stop(StopReason::user);
    const bool ended = (*job)->wait_ended(kCancelWait);
    write_json(res, ended ? 200 : 202, status_json((*job)->status(), (*job)->id()));
}

void HttpApi::Impl::job_events(const Request& req, Response& res) {
    const auto job = find_job(req);
    if (!job) return write_error(res, job.error());
    std::size_t last_seen = 0;
    const std::string last_id = req.get_header_value("Last-Event-ID");
    std::from_chars(last_id.data(), last_id.data() + last_id.size(), last_seen);
    auto stream = std::make_shared<EventStream>(*job, last_seen);
    if (stream->seen_everything()) {
        res.status = 204;  // an EventSource does not reconnect after a 204
        return;
    }
    if (streams.fetch_add(1) >= options.max_streams) {
        --streams;
        return write_error(res, too_many_streams(options.max_streams, kStreamRetryAfterS));
    }
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");  // proxies: pass events on as they come
    const ConnectionProbe probe = probe_for(req);
    // The provider blocks in next() for up to kEventWait, so the writer loop never spins; it
    // stops when the peer has gone, a write fails, or the last event is out.
    res.set_chunked_content_provider(
        "text/event-stream",
        [stream, probe](std::size_t, DataSink& sink) {
            if (!sink.is_writable() || probe.peer_gone()) return false;
            const std::string text = stream->next(kEventWait);
            if (!text.empty()) {
                if (!sink.write(text.data(), text.size())) return false;
                t_trace.streamed += text.size();
            }
            if (stream->ended()) sink.done();
            return true;
        },
        [this](bool) { --streams; });
}

void HttpApi::Impl::readyz(Response& res) const {
    if (draining) return write_error(res, server::draining(5));
    res.set_content("{\"status\":\"ready\"}\n", "application/json");
}

void HttpApi::Impl::web_file(const Request& req, Response& res, const WebAsset& asset) const {
    // Revalidated on every load (the ETag makes that a 304), so a new server's page is never
    // mixed with an old script from the cache.
    res.set_header("Cache-Control", "no-cache");
    res.set_header("ETag", std::string(asset.etag));
    if (asset.content_type.starts_with("text/html")) {
        res.set_header("Content-Security-Policy", std::string(kPagePolicy));
        res.set_header("Referrer-Policy", "no-referrer");
    }
    if (etag_matches(req, asset.etag)) {
        res.status = 304;
        return;
    }
    res.set_content(asset.body.data(), asset.body.size(), std::string(asset.content_type));
}

void HttpApi::Impl::speed_accuracy(Response& res) const {
    if (charts.speed_accuracy.empty()) return write_error(res, not_found(charts.missing));
    res.set_header("Cache-Control", "no-cache");
    res.set_content(charts.speed_accuracy, "application/json");
}

void HttpApi::Impl::scene_defaults_answer(const Request& req, Response& res) const {
    const SceneDefaults& defaults = scene_defaults();
    res.set_header("Cache-Control", "no-cache");
    res.set_header("ETag", defaults.etag);
    if (etag_matches(req, defaults.etag)) {
        res.status = 304;
        return;
    }
    res.set_content(defaults.json, "application/json");
}

void HttpApi::Impl::metrics_text(Response& res) {
    const Gauges gauges{jobs.queued(), jobs.running(),  streams.load(),
                        jobs.kept(),   jobs.accepted(), scenes.counts()};
    res.set_header("Cache-Control", "no-store");
    res.set_content(metrics.text(gauges), "text/plain; version=0.0.4; charset=utf-8");
}

// ---- HttpApi ----

HttpApi::HttpApi(ServerOptions options, Examples examples, AccessLog::Sink log_sink, Charts charts)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(examples), std::move(charts),
                                   std::move(log_sink))) {}

HttpApi::~HttpApi() {
    impl_->jobs.stop_accepting();
    impl_->jobs.stop_all(StopReason::drain);
    stop();
}

Expected<int, std::string> HttpApi::start() {
    Impl& i = *impl_;
    errno = 0;
    const int port =
        i.options.port == 0
            ? i.http.bind_to_any_port(i.options.host)
            : (i.http.bind_to_port(i.options.host, i.options.port) ? i.options.port : -1);
    if (port <= 0) {
        const std::string why = errno != 0 ? std::strerror(errno) : "cannot bind";
        return Unexpected{"cannot listen on " + i.options.host + ":" +
                          std::to_string(i.options.port) + ": " + why};
    }
    i.listener = std::thread([&i] { i.http.listen_after_bind(); });
    // stop() works only once the server runs; wait for that, so that a stop right after
    // start is not lost.
    for (int tries = 0; !i.http.is_running() && tries < 5000; ++tries)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return port;
}

void HttpApi::begin_drain() {
    impl_->draining = true;
    impl_->jobs.stop_accepting();
}

void HttpApi::drain(std::chrono::seconds timeout) {
    Impl& i = *impl_;
    begin_drain();
    const bool had_work = !i.jobs.wait_idle(Clock::now());
    if (!i.jobs.wait_idle(Clock::now() + timeout)) {
        i.jobs.stop_all(StopReason::drain);
        i.jobs.wait_idle(Clock::now() + kCancelGrace);
    }
    // The last answers (an image just rendered, a stream's last event) go out before the
    // listener stops; stopping it cuts off what is being written. A client that polls a job
    // it submitted gets a moment to see it end and fetch its image.
    if (had_work) std::this_thread::sleep_for(kResultGrace);
    const auto deadline = Clock::now() + kAnswerGrace;
    while ((i.open_requests > 0 || i.streams > 0) && Clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    stop();
}

void HttpApi::set_tokens(TokenSet tokens) {
    auto next = std::make_shared<const TokenSet>(std::move(tokens));
    const std::lock_guard lock(impl_->tokens_mutex);
    impl_->tokens = std::move(next);
}

void HttpApi::cancel_renders() {
    impl_->jobs.stop_all(StopReason::drain);
}

void HttpApi::stop() {
    Impl& i = *impl_;
    std::call_once(i.stopped, [&i] {
        if (i.http.is_running()) i.http.stop();
        if (i.listener.joinable()) i.listener.join();
    });
}

}  // namespace tessera::server
