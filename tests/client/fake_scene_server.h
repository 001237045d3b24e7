// A tessera-server stand-in that keeps scenes by id (GET/PUT /v1/scenes/{id}, POST
// /v1/render?scene=ID with an empty body, or with the scene as the body) and renders tiles
// with the renderer library, so its tiles are the local render's bytes. It counts what it was
// sent, and can be told to lie: another build, another size, forgetting scenes, not keeping.
#pragma once

#include <httplib.h>

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace tessera::client::test {

class FakeSceneServer {
  public:
    struct Options {
        std::string version = "1.0.0", build = "fake";
        int width = 0;           // >0: claims this width instead of the scene's
        bool keep = true;        // false: answers "kept": false, and 404s tiles by id
        int forget_every = 0;    // >0: forgets the scene after every this many tiles by id
        bool amnesiac = false;   // says it keeps the scene, and keeps nothing
        std::string tile_build;  // not empty: the build its tiles say (replicas that differ)
        std::string warnings;    // not empty: the scene answers' "warnings", as JSON text
        int warnings_more = 0;   // >0: their "warnings_more"
    };
    FakeSceneServer() : FakeSceneServer(Options{}) {}
    explicit FakeSceneServer(Options options);
    ~FakeSceneServer();

    std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
    // Forgets every scene, as an eviction would.
    void forget();

    std::atomic<int> gets{0}, puts{0}, tiles_by_id{0}, tiles_with_body{0}, not_found{0}, forgets{0};

  private:
    void render(const httplib::Request& req, httplib::Response& res);

    Options options_;
    std::mutex mutex_;
    std::map<std::string, std::string> scenes_;  // id -> text
    int tiles_since_forget_ = 0;
    httplib::Server server_;
    int port_ = 0;
    std::thread thread_;
};

}  // namespace tessera::client::test
