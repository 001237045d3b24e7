// A real tessera-server in the test process: HttpApi on port 0 of 127.0.0.1, answering on its
// own thread, with a real cpp-httplib client; plus the scenes and small helpers the server
// tests share. Timeouts here only catch hangs; no test asserts how fast anything is.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "http_api.h"
#include "options.h"
#include "tessera/region.h"

namespace tessera::server::test {

// What the tests run with unless they say otherwise: one tracing thread (so that two renders
// can run at once on a small machine), room for a few renders, and the repository's scenes.
ServerOptions test_options();

class TestServer {
  public:
    explicit TestServer(ServerOptions options = test_options());
    ~TestServer();

    int port() const { return port_; }
    // A client with generous timeouts (a hang fails the test instead of stalling it).
    httplib::Client client() const;
    std::vector<std::string> log_lines() const;
    HttpApi& api() { return *api_; }

  private:
    mutable std::mutex log_mutex_;
    std::vector<std::string> log_;
    std::unique_ptr<HttpApi> api_;
    int port_ = 0;
};

// A scene of a sphere under a point light: `samples` per pixel, a grey background so that
// every rendered pixel differs from black.
std::string sphere_scene(int width, int height, int samples = 1);

// A render that would take minutes (4096 samples a pixel) but whose tile rows are short, for
// tests that stop renders.
std::string long_scene();

// Polls `condition` every 5 ms for up to `limit`; true once it holds.
bool eventually(const std::function<bool()>& condition,
                std::chrono::milliseconds limit = std::chrono::seconds(20));

// The value of one sample line of the server's /metrics ("tessera_renders_in_flight"), or -1.
double metric(const TestServer& server, const std::string& sample);

// A JSON body's "error" object (or null when the body has none).
nlohmann::json error_of(const httplib::Result& res);

// Sends raw bytes on a new connection and returns everything the server answers until it
// closes or `wait` passes without a byte.
std::string raw_exchange(int port, const std::string& bytes,
                         std::chrono::milliseconds wait = std::chrono::seconds(5));

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& png);

// One parsed server-sent event.
struct Event {
    std::string id;
    std::string name;
    nlohmann::json data;
};
std::vector<Event> parse_events(const std::string& text);

// Reads a job's event stream to its end.
std::vector<Event> read_events(const TestServer& server, const std::string& job_id,
                               const httplib::Headers& headers = {});

// Submits a job; returns its id (fails the test on anything but 202).
std::string submit_job(const TestServer& server, const std::string& scene,
                       const std::string& query = "");

// Waits until the job has ended; returns its final status.
nlohmann::json wait_job(const TestServer& server, const std::string& id);

}  // namespace tessera::server::test
