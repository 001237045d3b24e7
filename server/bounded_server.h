// cpp-httplib 0.11.4 bounds each read of a request (5 s without a byte) but neither the request
// as a whole nor its header lines: a client that sends a byte every few seconds (slow loris)
// holds a worker for as long as it likes, so a few dozen such clients take every worker and the
// server answers nobody; and one that sends header lines without end grows the request's
// header map without end (200 MB in 5 s on loopback). BoundedServer serves each connection
// itself, with the keep-alive loop of cpp-httplib's own process_and_close_socket but over a
// stream of its own, so that each request must arrive, headers and body, within a time limit,
// with at most a bounded number of header bytes. The rest (parsing, routing, answers) is
// cpp-httplib's process_request, unchanged.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstddef>

namespace tessera::server {

struct RequestBounds {
    // From the first byte of a request to the last byte of its body (--request-timeout-s).
    std::chrono::seconds read_time{60};
    // Request line and header lines together; nginx's default takes 4 lines of 8 KiB, and
    // cpp-httplib refuses any one line over 8 KiB.
    std::size_t header_bytes = 64 << 10;
    // How long, in all, an answer may wait for its client to take its bytes (every write's
    // waits added up, not one write's); past it the connection is closed. The time a
    // streamed answer spends waiting for news (an event stream) does not count.
    std::chrono::seconds write_time{60};
};

class BoundedServer : public httplib::Server {
  public:
    explicit BoundedServer(RequestBounds bounds) : bounds_(bounds) {}

    // For the request being handled on this thread (cpp-httplib reads, routes and answers a
    // request on one worker thread):
    // its headers are all in; from now on its reads are its body's.
    static void headers_done();
    // reading it (headers or body) ran past bounds.read_time.
    static bool timed_out();
    // its headers passed bounds.header_bytes.
    static bool headers_too_large();
    // When reading the request (headers and body) must have ended.
    static std::chrono::steady_clock::time_point read_deadline();
    // Its answer ran past bounds.write_time (the connection is then closed).
    static bool write_timed_out();

    const RequestBounds& bounds() const { return bounds_; }

  private:
    bool process_and_close_socket(socket_t sock) override;

    RequestBounds bounds_;
};

}  // namespace tessera::server
