// A tessera-server in the test's own process, on a free port: the real HTTP API the client
// talks to, without a process to start.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "http_api.h"

namespace tessera::client {

class LocalServer {
  public:
    // `scene_cache_bytes`: the budget of its kept scenes (0: the default).
    explicit LocalServer(std::uint64_t scene_cache_bytes = 0) {
        server::ServerOptions o;
        o.port = 0;
        o.threads = 1;
        o.max_concurrent = 2;
        if (scene_cache_bytes > 0) o.scene_cache_bytes = scene_cache_bytes;
        api_ = std::make_unique<server::HttpApi>(o, server::Examples{});
        const auto port = api_->start();
        EXPECT_TRUE(port.has_value());
        url_ = "http://127.0.0.1:" + std::to_string(port ? *port : 0);
    }
    const std::string& url() const { return url_; }
    void kill() { api_.reset(); }

  private:
    std::unique_ptr<server::HttpApi> api_;
    std::string url_;
};

}  // namespace tessera::client
