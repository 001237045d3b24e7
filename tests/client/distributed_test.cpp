// Distributed tile renders against real servers (in-process, on port 0), a failing one among
// them: the stitched image is the local render's, byte for byte.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <memory>
#include <thread>

#include "local_server.h"
#include "tessera/client/distributed.h"
#include "tessera/client/scene_id.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

// A small scene with reflection, refraction, an area light and several samples.
const char* kScene = R"({
  "image": {"width": 96, "height": 72},
  "camera": {"position": [0, 2.5, -8], "look_at": [0, 0.9, 0], "fov": 46.8264},
  "render": {"samples": 2, "background": [0.45, 0.62, 0.92]},
  "materials": {"glass": {"diffuse": 0, "transparency": 0.9, "reflectivity": 0.1, "ior": 1.5},
                "floor": {"pattern": {"type": "checker", "color": [0.1, 0.1, 0.1]}}},
  "lights": [{"type": "rect", "corner": [-2, 6, -2], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2],
              "samples": 9}],
  "objects": [{"type": "plane", "material": "floor"},
              {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "glass"},
              {"type": "sphere", "center": [2, 0.5, 1], "radius": 0.5}]
})";

Scene scene() {
    return parse_scene(kScene).value();
}

std::vector<std::uint8_t> local(ImageFormat format, std::optional<Region> region = {}) {
    const Scene s = scene();
    RenderOptions o;
    o.region = region;
    return encode(render(World(s), o).image, format, s.render.transfer);
}

// A server that answers 503 to its first `failures` tile requests, then proxies them to
// `good`; it proxies the scene's GET and PUT at once.
class FlakyServer {
  public:
    FlakyServer(std::string good, int failures) : good_(std::move(good)), left_(failures) {
        auto forward = [](const httplib::Result& r, httplib::Response& res) {
            res.status = r ? r->status : 502;
            if (!r) return;
            for (const auto& [k, v] : r->headers) {
                if (k.starts_with("X-")) res.set_header(k, v);
            }
            res.set_content(r->body, r->get_header_value("Content-Type"));
        };
        server_.Get(R"(/v1/scenes/(.+))",
                    [this, forward](const httplib::Request& req, httplib::Response& res) {
                        httplib::Client c(good_);
                        forward(c.Get(req.path.c_str()), res);
                    });
        server_.Put(R"(/v1/scenes/(.+))",
                    [this, forward](const httplib::Request& req, httplib::Response& res) {
                        httplib::Client c(good_);
                        forward(c.Put(req.path.c_str(), req.body, "application/json"), res);
                    });
        server_.Post("/v1/render", [this](const httplib::Request& req, httplib::Response& res) {
            if (left_.fetch_sub(1) > 0) {
                res.status = 503;
                res.set_header("Retry-After", "1");
                res.set_content(R"({"error": {"code": "busy", "message": "busy"}})",
                                "application/json");
                return;
            }
            httplib::Client c(good_);
            auto r = c.Post((req.path + "?" + query(req)).c_str(), req.body, "application/json");
            res.status = r ? r->status : 502;
            if (r) {
                for (const auto& [k, v] : r->headers) {
                    if (k.starts_with("X-")) res.set_header(k, v);
                }
                res.set_content(r->body, r->get_header_value("Content-Type"));
            }
        });
        port_ = server_.bind_to_any_port("127.0.0.1");
        thread_ = std::thread([this] { server_.listen_after_bind(); });
    }
    ~FlakyServer() {
        server_.stop();
        thread_.join();
    }
    std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  private:
    static std::string query(const httplib::Request& req) {
        std::string q;
        for (const auto& [k, v] : req.params)
            q += (q.empty() ? "" : "&") + k + "=" + v;
        return q;
    }
    std::string good_;
    std::atomic<int> left_;
    httplib::Server server_;
    int port_ = 0;
    std::thread thread_;
};

TEST(Distributed, TwoServersGiveTheLocalBytes) {
    LocalServer a, b;
    for (ImageFormat format : {ImageFormat::png, ImageFormat::pfm}) {
        DistributedOptions o;
        o.servers = {a.url(), b.url()};
        o.tile_size = 20;
        o.format = format;
        int progress_calls = 0;
        o.on_progress = [&](const DistributedProgress& p) {
            ++progress_calls;
            EXPECT_LE(p.tiles_done, p.tiles_total);
        };
        const auto r = render_distributed(kScene, o);
        ASSERT_TRUE(r.has_value()) << r.error().message;
        EXPECT_EQ(r->image, local(format));
        EXPECT_EQ(r->tiles, 5 * 4);
        EXPECT_EQ(progress_calls, 20);
        EXPECT_EQ(r->servers[0].tiles + r->servers[1].tiles, 20);
        EXPECT_GT(r->servers[0].tiles, 0);  // both servers worked
        EXPECT_GT(r->servers[1].tiles, 0);
        EXPECT_EQ(r->retries, 0);
        EXPECT_GT(r->rays, 0u);
        // The scene went up once a server, for the first format; the second found it there.
        for (const ServerReport& s : r->servers) {
            EXPECT_EQ(s.uploads, format == ImageFormat::png ? 1 : 0) << s.url;
            EXPECT_FALSE(s.build.empty());
        }
    }
}

TEST(Distributed, ASceneForgottenMidRenderIsUploadedAgain) {
    LocalServer a;
    DistributedOptions o;
    o.servers = {a.url()};
    o.tile_size = 16;
    o.parallel = 2;
    o.retries = 0;  // the 404 must not count as a failed attempt
    std::atomic<bool> deleted{false};
    // After the third tile, the server forgets the scene, as an eviction would.
    o.on_progress = [&](const DistributedProgress& p) {
        if (p.tiles_done == 3 && !deleted.exchange(true)) {
            httplib::Client c(a.url());
            const auto r = c.Delete("/v1/scenes/" + scene_id(kScene));
            EXPECT_TRUE(r && r->status / 100 == 2) << (r ? r->status : 0);
        }
    };
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_TRUE(deleted);
    EXPECT_EQ(r->image, local(ImageFormat::png));
    EXPECT_EQ(r->servers[0].uploads, 2);
    EXPECT_EQ(r->retries, 0);
}

TEST(Distributed, ASceneEvictedMidRenderIsUploadedAgain) {
    // Room for one kept scene: another client's upload mid-render evicts ours (no render holds
    // it between two tiles of one request at a time), and our next tile finds it gone.
    const std::uint64_t one_scene = World(scene()).info().bytes + 1024;
    LocalServer a(one_scene * 3 / 2);
    std::string other = kScene;
    other.replace(other.find("\"samples\": 2"), 12, "\"samples\": 3");
    DistributedOptions o;
    o.servers = {a.url()};
    o.tile_size = 16;
    o.parallel = 1;
    o.retries = 0;  // the 404 must not count as a failed attempt
    std::atomic<bool> evicted{false};
    o.on_progress = [&](const DistributedProgress& p) {
        if (p.tiles_done == 3 && !evicted.exchange(true)) {
            httplib::Client c(a.url());
            const auto r = c.Put("/v1/scenes/" + scene_id(other), other, "application/json");
            ASSERT_TRUE(r);
            EXPECT_EQ(r->status, 201);
            EXPECT_NE(r->body.find("\"kept\":true"), std::string::npos) << r->body;
        }
    };
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_TRUE(evicted);
    EXPECT_EQ(r->image, local(ImageFormat::png));
    EXPECT_EQ(r->servers[0].uploads, 2);
    EXPECT_EQ(r->retries, 0);
    httplib::Client c(a.url());
    const auto metrics = c.Get("/metrics");
    ASSERT_TRUE(metrics);
    // Ours went for the other, then the other for ours.
    EXPECT_NE(metrics->body.find("tessera_scene_cache_evictions_total 2"), std::string::npos)
        << metrics->body;
}

TEST(Distributed, AServerKilledMidRenderLeavesItsTilesToTheOther) {
    LocalServer a, b;
    DistributedOptions o;
    o.servers = {a.url(), b.url()};
    o.tile_size = 12;
    std::atomic<bool> kill{false};
    o.on_progress = [&](const DistributedProgress& p) {
        if (p.tiles_done == 4) kill = true;
    };
    // Killed from a thread of its own: the progress callback runs under the client's lock,
    // and a server's end waits for the answers in flight.
    std::thread killer([&] {
        while (!kill)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        b.kill();
    });
    const auto r = render_distributed(kScene, o);
    kill = true;
    killer.join();
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local(ImageFormat::png));
    EXPECT_EQ(r->servers[0].tiles + r->servers[1].tiles, r->tiles);
    EXPECT_LT(r->servers[1].tiles, r->tiles);
}

TEST(Distributed, ARegionGivesTheLocalRegionsBytes) {
    LocalServer a;
    DistributedOptions o;
    o.servers = {a.url()};
    o.tile_size = 16;
    o.region = Region{10, 7, 53, 41};
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local(ImageFormat::png, o.region));
}

TEST(Distributed, FailedTilesAreRetriedElsewhereAndReported) {
    LocalServer good;
    FlakyServer flaky(good.url(), 4);
    DistributedOptions o;
    o.servers = {flaky.url(), good.url(), "http://127.0.0.1:9"};  // 9: nothing listens
    o.tile_size = 24;
    o.retries = 3;
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local(ImageFormat::png));
    EXPECT_GT(r->retries, 0);
    EXPECT_EQ(static_cast<std::size_t>(r->retries), r->retry_log.size());
    EXPECT_GT(r->servers[2].failures, 0);
    EXPECT_EQ(r->servers[2].tiles, 0);
}

TEST(Distributed, AnInvalidSceneIsTheServersMessage) {
    LocalServer a;
    const char* bad = R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1}]})";
    // Not parsed here: the server refuses it at its upload.
    DistributedOptions o;
    o.servers = {a.url()};
    const auto r = render_distributed(bad, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_TRUE(r.error().invalid_scene);
    EXPECT_NE(r.error().message.find("/objects/0/radius: must be greater than 0"),
              std::string::npos)
        << r.error().message;
}

TEST(Distributed, NoServerAnsweringIsAClearFailure) {
    DistributedOptions o;
    o.servers = {"http://127.0.0.1:9"};
    o.retries = 1;
    const auto r = render_distributed(kScene, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_FALSE(r.error().invalid_scene);
    EXPECT_NE(r.error().message.find("http://127.0.0.1:9: cannot connect"), std::string::npos)
        << r.error().message;
}

TEST(Distributed, CancelStopsIt) {
    LocalServer a;
    std::atomic<bool> cancel{true};
    DistributedOptions o;
    o.servers = {a.url()};
    o.cancel = &cancel;
    const auto r = render_distributed(kScene, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().message, "cancelled");
}

}  // namespace
}  // namespace tessera::client
