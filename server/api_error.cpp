#include "api_error.h"

#include <httplib.h>

#include <atomic>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

namespace tessera::server {

namespace {

ApiError make(int status, std::string code, std::string message) {
    ApiError e;
    e.status = status;
    e.code = std::move(code);
    e.message = std::move(message);
    return e;
}

}  // namespace

ApiError scene_refused(const SceneError& s) {
    ApiError e;
    // Text that is not a scene at all is a malformed request; a readable scene that breaks
    // a rule of the format is well-formed but unprocessable.
    e.status = s.code == ErrorCode::invalid_scene ? 422 : 400;
    e.code = code_name(s.code);
    e.message = s.message;
    e.path = s.path;
    e.line = s.line;
    e.column = s.column;
    return e;
}

ApiError bad_request(std::string message) {
    return make(400, "bad_request", std::move(message));
}

ApiError not_found(std::string message) {
    return make(404, "not_found", std::move(message));
}

ApiError method_not_allowed(std::string_view method, std::string_view path, std::string allow) {
    ApiError e = make(405, "method_not_allowed",
                      std::string(method) + " is not allowed on " + std::string(path) +
                          " (allowed: " + allow + ")");
    e.allow = std::move(allow);
    return e;
}

ApiError body_too_large(std::uint64_t size, std::uint64_t limit) {
    const std::string limit_text =
        std::to_string(limit) + " bytes (--max-body-mb " + std::to_string(limit >> 20) + ")";
    if (size > 0) {
        return make(
            413, "body_too_large",
            "body of " + std::to_string(size) + " bytes is over the limit of " + limit_text);
    }
    return make(413, "body_too_large", "body is over the limit of " + limit_text);
}

ApiError over_limit(std::string message, std::string path) {
    ApiError e = make(413, "over_limit", std::move(message));
    e.path = std::move(path);
    return e;
}

ApiError render_timeout(int limit_s) {
    return make(413, "render_timeout",
                "render stopped after " + std::to_string(limit_s) +
                    " s: over the limit of --render-timeout-s " + std::to_string(limit_s));
}

ApiError request_timeout(int limit_s) {
    return make(408, "request_timeout",
                "the request did not arrive within " + std::to_string(limit_s) +
                    " s (--request-timeout-s " + std::to_string(limit_s) + ")");
}

ApiError headers_too_large(std::size_t limit_bytes) {
    return make(431, "headers_too_large",
                "the request line and headers are over the limit of " +
                    std::to_string(limit_bytes) + " bytes");
}

namespace {

// A 503 busy: `what` is taken, and the client may retry after `retry_after_s`.
ApiError busy_because(const std::string& what, int retry_after_s) {
    ApiError e = make(503, "busy", what + "; retry after " + std::to_string(retry_after_s) + " s");
    e.retry_after_s = retry_after_s;
    return e;
}

}  // namespace

ApiError busy(int retry_after_s) {
    return busy_because("every render slot and queue place is taken", retry_after_s);
}

ApiError too_many_streams(int limit, int retry_after_s) {
    return busy_because("the limit of " + std::to_string(limit) +
                            " event streams open at once (--max-streams) is reached",
                        retry_after_s);
}

ApiError bodies_busy(int retry_after_s) {
    return busy_because("too many large scenes are being read at once", retry_after_s);
}

ApiError too_many_images(int limit, int retry_after_s) {
    return busy_because(
        "the limit of " + std::to_string(limit) + " job images being sent at once is reached",
        retry_after_s);
}

ApiError draining(int retry_after_s) {
    ApiError e = make(503, "draining", "the server is shutting down and takes no new work");
    e.retry_after_s = retry_after_s;
    return e;
}

ApiError out_of_memory() {
    ApiError e = make(503, "out_of_memory", "the server ran out of memory for this render");
    e.retry_after_s = 5;
    return e;
}

ApiError bad_scene_id(std::string_view id) {
    // An id can be anything a client wrote: only its start is quoted.
    const std::string shown(id.substr(0, 80));
    return make(400, "bad_scene_id",
                "scene id '" + shown + (id.size() > 80 ? "...'" : "'") +
                    ": must be the lowercase hex SHA-256 of the scene (64 digits 0-9a-f)");
}

ApiError scene_hash_mismatch(std::string_view id, std::string_view computed) {
    return make(422, "scene_hash_mismatch",
                "the body's SHA-256 is " + std::string(computed) + ", not the id " +
                    std::string(id) + " of the URL: upload it to /v1/scenes/" +
                    std::string(computed) + " (the hash of the bytes as sent)");
}

ApiError scene_not_found(std::string_view id) {
    return make(404, "scene_not_found",
                "no scene " + std::string(id) +
                    " is kept here (never uploaded, or evicted since): upload it again with "
                    "PUT /v1/scenes/" +
                    std::string(id));
}

ApiError scene_and_body(std::string_view id) {
    return make(400, "bad_request",
                "the request names the kept scene scene=" + std::string(id) +
                    " and sends a scene in its body too: send one of them (an empty body with "
                    "?scene=, or the scene without it)");
}

ApiError bad_part(std::string_view name, std::string_view why) {
    return make(400, "bad_part", "part \"" + std::string(name) + "\": " + std::string(why));
}

ApiError client_closed() {
    // nginx's "client closed request": the client went away before the answer.
    return make(499, "client_closed", "the client closed the connection before the answer");
}

ApiError internal(std::string_view what) {
    // Ids differ from one process to the next, so that a log line is found by its id alone.
    static std::atomic<std::uint32_t> next{std::random_device{}()};
    char id[16];
    std::snprintf(id, sizeof id, "%08x", next.fetch_add(0x9e3779b9u));
    std::fprintf(stderr, "tessera-server: internal error %s: %.*s\n", id,
                 static_cast<int>(what.size()), what.data());
    return make(500, "internal",
                std::string("internal error ") + id + " (the server's log has the details)");
}

ApiError unauthorized(bool token_sent) {
    ApiError e = make(401, "unauthorized",
                      token_sent ? "the bearer token is not one this server takes"
                                 : "this server needs a token: send Authorization: Bearer TOKEN");
    e.authenticate = true;
    return e;
}

ApiError multiple_ranges(std::size_t count) {
    return make(416, "bad_range",
                "Range names " + std::to_string(count) +
                    " ranges: at most one is served (ask for one range, or none)");
}

ApiError library_status(int status) {
    switch (status) {
        case 400:
            return bad_request("the request could not be read as HTTP/1.1");
        case 404:
            return not_found("no such route");
        case 413:
            return make(413, "body_too_large", "the request is too large");
        case 414:
            return make(414, "uri_too_long", "the request target is too long");
        case 415:
            return make(415, "unsupported_encoding",
                        "the body's Content-Encoding is not supported");
        case 416:
            return make(416, "bad_range", "the Range header cannot be satisfied");
        default:
            if (status >= 500) return internal("status " + std::to_string(status));
            return make(status, "bad_request",
                        "the request was refused (" + std::to_string(status) + ")");
    }
}

nlohmann::json error_object(const ApiError& e) {
    nlohmann::json o = {{"code", e.code}, {"message", e.message}};
    // A broken rule of a JSON scene always has its place, "" (the whole document) included;
    // an NFF scene has a line instead, since there is no JSON to point into.
    if (!e.path.empty() || (e.code == "invalid_scene" && e.line == 0)) o["path"] = e.path;
    if (e.line > 0) {
        o["line"] = e.line;
        if (e.column > 0) o["column"] = e.column;
    }
    return o;
}

void write_error(httplib::Response& res, const ApiError& e) {
    res.status = e.status;
    if (e.retry_after_s > 0) res.set_header("Retry-After", std::to_string(e.retry_after_s));
    if (!e.allow.empty()) res.set_header("Allow", e.allow);
    if (e.authenticate) res.set_header("WWW-Authenticate", "Bearer");
    res.set_header("Cache-Control", "no-store");
    const nlohmann::json body = {{"error", error_object(e)}};
    // Messages can quote the request (an unknown key); bytes that are not UTF-8 are replaced
    // rather than failing the answer.
    res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
                    "application/json");
}

}  // namespace tessera::server
