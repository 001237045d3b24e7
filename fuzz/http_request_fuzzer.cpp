// libFuzzer target: the HTTP request path of POST /v1/render and POST /v1/jobs up to the
// renderer. The input is the raw bytes a client sends on one connection (one request or
// several, kept alive); cpp-httplib's own request reader parses them (Server::process_request,
// reached through a subclass, over an in-memory stream instead of a socket), and the server's
// checks run on what it read, in the order http_api.cpp runs them: the route and the declared
// Content-Length before the body (precheck), then the query, the body within --max-body-mb,
// the scene, its region and the limits (check_render_request). The work is not started: the
// fuzzer stops where the server would hand the request to the render pool, so that it runs
// thousands of requests a second and no input's cost depends on how long its render takes.
#include <httplib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api_error.h"
#include "fuzz_check.h"
#include "options.h"
#include "request_checks.h"

namespace {

using httplib::ContentReader;
using httplib::Request;
using httplib::Response;

// A connection whose client has sent `bytes` and then closed its side; answers are dropped.
class BytesStream : public httplib::Stream {
  public:
    explicit BytesStream(std::string_view bytes) : rest_(bytes) {}

    bool at_end() const { return rest_.empty(); }

    bool is_readable() const override { return true; }
    bool is_writable() const override { return true; }
    ssize_t read(char* ptr, std::size_t size) override {
        const std::size_t n = std::min(size, rest_.size());
        std::memcpy(ptr, rest_.data(), n);
        rest_.remove_prefix(n);
        return static_cast<ssize_t>(n);
    }
    ssize_t write(const char* ptr, std::size_t size) override {
        // FUZZ_HTTP_TRACE=1: the status line of every answer on stderr, to see what an input
        // of the corpus does.
        static const bool trace = std::getenv("FUZZ_HTTP_TRACE") != nullptr;
        const std::string_view bytes(ptr, size);
        if (bytes.starts_with("HTTP/")) {
            if (trace) std::fprintf(stderr, "%.*s\n", static_cast<int>(bytes.find('\r')), ptr);
            // No input is the server's fault: every answer is a success or a refusal.
            FUZZ_CHECK(!bytes.starts_with("HTTP/1.1 5") && !bytes.starts_with("HTTP/1.0 5"));
        }
        return static_cast<ssize_t>(size);
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        ip = "127.0.0.1";
        port = 40000;
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        ip = "127.0.0.1";
        port = 8080;
    }
    // No socket; -1 also stays clear of the FD_SETSIZE check process_request makes.
    socket_t socket() const override { return -1; }

  private:
    std::string_view rest_;
};

// Every refusal is a 4xx, never a 500 (the server's promise for any input, docs/http-api.md),
// and its body is the one error shape: {"error": {"code": "...", "message": "...", ...}}.
void refuse(Response& res, const tessera::server::ApiError& e) {
    FUZZ_CHECK(e.status >= 400 && e.status < 500);
    tessera::server::write_error(res, e);
    const auto body = nlohmann::json::parse(res.body, nullptr, /*allow_exceptions=*/false);
    FUZZ_CHECK(body.is_object() && body.size() == 1 && body.contains("error"));
    const auto& error = body["error"];
    FUZZ_CHECK(error.is_object() && error.value("code", "") == e.code);
    FUZZ_CHECK(error.contains("message") && error["message"].is_string() &&
               !error["message"].get<std::string>().empty());
}

class FuzzServer : public httplib::Server {
  public:
    FuzzServer() {
        // As HttpApi configures it: the payload backstop at --max-body-mb.
        set_payload_max_length(limits_.max_body_bytes);
        set_pre_routing_handler([this](const Request& req, Response& res) {
            // precheck(): only the two render routes lead anywhere here. A refusal here leaves
            // any body unread.
            body_unread_ = true;
            if (req.path != "/v1/render" && req.path != "/v1/jobs") {
                refuse(res, tessera::server::not_found("no route " + req.path));
                return HandlerResponse::Handled;
            }
            if (req.method != "POST") {
                refuse(res, tessera::server::method_not_allowed(req.method, req.path, "POST"));
                return HandlerResponse::Handled;
            }
            if (auto refused = tessera::server::check_content_length(
                    req.get_header_value("Content-Length"), limits_.max_body_bytes)) {
                refuse(res, *refused);
                return HandlerResponse::Handled;
            }
            body_unread_ = false;
            return HandlerResponse::Unhandled;
        });
        const auto render = [this](const Request& req, Response& res, const ContentReader& r) {
            handle(req, res, r);
        };
        Post("/v1/render", render);
        Post("/v1/jobs", render);
    }

    void serve(std::string_view bytes) {
        BytesStream stream(bytes);
        bool closed = false;
        // Keep-alive: the requests of one connection, as process_and_close_socket reads them.
        // The server ends a connection whose request body it refused to read (the logger's
        // end_unread in http_api.cpp), so what follows such a body is never read as a request.
        for (int i = 0; i < 8 && !closed && !stream.at_end(); ++i) {
            body_unread_ = false;
            if (!process_request(stream, /*close_connection=*/false, closed, nullptr)) break;
            if (body_unread_) break;
        }
    }

  private:
    void handle(const Request& req, Response& res, const ContentReader& reader) {
        body_unread_ = true;
        auto query = tessera::server::parse_render_query(req.params);
        if (!query) {
            return refuse(res, query.error());
        }
        // read_body(): multipart refused unread, then what the handler gathers, counted
        // against the limit as it comes.
        if (req.is_multipart_form_data()) {
            return refuse(res, tessera::server::bad_request("multipart/form-data"));
        }
        body_unread_ = false;
        std::string body;
        bool over = false;
        const bool read = reader([&](const char* data, std::size_t length) {
            if (body.size() + length > limits_.max_body_bytes) {
                over = true;
                return false;
            }
            body.append(data, length);
            return true;
        });
        if (over) return refuse(res, tessera::server::body_too_large(0, limits_.max_body_bytes));
        if (!read) return refuse(res, tessera::server::bad_request("body cut short"));
        auto request = tessera::server::check_render_request(
            std::move(query).value(), body, req.get_header_value("Content-Type"), limits_);
        if (!request) {
            return refuse(res, request.error());
        }
        // What the render pool is handed: a region inside the image and within every limit.
        const tessera::Region& region = request->region;
        const tessera::Scene& scene = request->scene.scene();
        const tessera::ImageSpec& image = scene.image;
        FUZZ_CHECK(region.fits_inside(image.width, image.height));
        FUZZ_CHECK(region.pixel_count() <= limits_.max_pixels);
        FUZZ_CHECK(scene.render.samples <= limits_.max_samples);
        FUZZ_CHECK(scene.render.max_depth <= limits_.max_depth);
        FUZZ_CHECK(tessera::triangle_count(scene) <= limits_.max_triangles);
        res.status = 202;
    }

    // The server's defaults (docs/cli.md), which is what a request meets unless its operator
    // changed them.
    const tessera::server::Limits limits_{};
    bool body_unread_ = false;  // the last request's handler answered without reading its body
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // One server for the whole run, as a real one serves every connection; it holds no state
    // between requests (no jobs are started).
    static FuzzServer server;
    server.serve(std::string_view(reinterpret_cast<const char*>(data), size));
    return 0;
}
