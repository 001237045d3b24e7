// The HTTP API v1 (docs/http-api.md) on cpp-httplib: the route table, one thin handler per
// route (parse the request, call the library or the job manager, write the answer), the web
// page's files (embedded in the binary: web_assets.h), and what every request passes through
// once (route and size checks before the body is read, the one error body, the access log,
// the metrics). Owns the listener thread.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "access_log.h"
#include "charts.h"
#include "examples.h"
#include "options.h"
#include "tessera/expected.h"
#include "tokens.h"

namespace tessera::server {

class HttpApi {
  public:
    HttpApi(ServerOptions options, Examples examples, AccessLog::Sink log_sink = {},
            Charts charts = {});
    ~HttpApi();  // stops at once: renders are cancelled, the listener joined
    HttpApi(const HttpApi&) = delete;
    HttpApi& operator=(const HttpApi&) = delete;

    // Binds options.host:options.port and starts answering on a thread of its own. Returns
    // the port (the one chosen when options.port is 0), or why it could not listen.
    Expected<int, std::string> start();

    // Stops taking work: /readyz answers 503, new renders and jobs get 503 with Retry-After;
    // everything else (job status, images, events, metrics) is still answered.
    void begin_drain();

    // The whole drain: begin_drain(), wait for the renders in flight (queued ones included)
    // up to `timeout`, cancel what is left, let answers being written finish, then stop
    // listening. Returns once the listener has stopped.
    void drain(std::chrono::seconds timeout);

    // From now on every route but /healthz, /readyz, the page's files (and /metrics with
    // --metrics-public) needs `Authorization: Bearer` of one of `tokens`. A later call replaces
    // the set whole (SIGHUP); renders in flight go on, and a job stays its token's.
    void set_tokens(TokenSet tokens);

    // Cancels every render not yet ended (a drain in a hurry).
    void cancel_renders();

    // Stops listening now (answers being written are cut off).
    void stop();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tessera::server
