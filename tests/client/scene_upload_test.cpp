// The scene's way to the servers (fake ones that keep scenes, tests/client/fake_scene_server.h):
// uploaded once and only where it is missing, uploaded again where a server forgot it, sent in
// each tile's body where a server will not keep it; and the checks before stitching: one
// build, one size.
#include <gtest/gtest.h>

#include <httplib.h>

#include "fake_scene_server.h"
#include "tessera/client/distributed.h"
#include "tessera/client/scene_id.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

using test::FakeSceneServer;

const std::string kScene = R"({
  "image": {"width": 40, "height": 32},
  "camera": {"position": [0, 1, -5], "look_at": [0, 0, 0], "fov": 40},
  "render": {"samples": 2},
  "lights": [{"type": "point", "position": [3, 5, -3]}],
  "objects": [{"type": "plane"}, {"type": "sphere", "center": [0, 0.5, 0], "radius": 1}]
})";

std::vector<std::uint8_t> local(ImageFormat format = ImageFormat::png) {
    const Scene s = parse_scene(kScene).value();
    return encode(render(World(s), RenderOptions{}).image, format, s.render.transfer);
}

DistributedOptions over(std::vector<std::string> urls, int tile = 8) {
    DistributedOptions o;
    o.servers = std::move(urls);
    o.tile_size = tile;
    o.retries = 1;
    return o;
}

void put_scene(const FakeSceneServer& server) {
    httplib::Client c(server.url());
    const auto r = c.Put("/v1/scenes/" + scene_id(kScene), kScene, "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201);
}

TEST(SceneUpload, OnlyWhereMissing) {
    FakeSceneServer a, b;
    put_scene(a);
    const auto r = render_distributed(kScene, over({a.url(), b.url()}));
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local());
    EXPECT_EQ(a.puts, 1);  // put_scene's alone
    EXPECT_EQ(b.puts, 1);
    EXPECT_EQ(a.gets, 1);  // asked once each
    EXPECT_EQ(b.gets, 1);
    EXPECT_EQ(r->servers[0].uploads, 0);
    EXPECT_EQ(r->servers[1].uploads, 1);
    EXPECT_EQ(a.tiles_with_body + b.tiles_with_body, 0);
    EXPECT_EQ(a.tiles_by_id + b.tiles_by_id, r->tiles);
    EXPECT_EQ(r->scene_id, scene_id(kScene));
}

TEST(SceneUpload, OncePerServerForAWholeRenderThenSmallTileRequests) {
    FakeSceneServer a, b;
    DistributedOptions o = over({a.url(), b.url()});
    o.parallel = 6;
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local());
    EXPECT_EQ(r->tiles, 5 * 4);
    for (const auto* s : {&a, &b}) {
        EXPECT_EQ(s->puts, 1);
        EXPECT_EQ(s->tiles_with_body, 0);
    }
    for (const ServerReport& s : r->servers) {
        EXPECT_EQ(s.uploads, 1);
        // The scene once, with its request's line and headers.
        EXPECT_GE(s.upload_bytes, kScene.size());
        EXPECT_LE(s.upload_bytes, kScene.size() + 400);
        // The scene's GET and the tiles: a few hundred bytes each at most.
        EXPECT_GT(s.request_bytes, 0u);
        EXPECT_LE(s.request_bytes, 400u * static_cast<unsigned>(s.tiles + 1)) << s.url;
        EXPECT_EQ(s.version, "1.0.0");
        EXPECT_EQ(s.build, "fake");
    }
}

TEST(SceneUpload, AForgottenSceneIsUploadedAgainAndTheImageIsTheSame) {
    FakeSceneServer::Options forgetful;
    forgetful.forget_every = 4;
    FakeSceneServer a(forgetful);
    DistributedOptions o = over({a.url()});
    o.parallel = 4;
    o.retries = 0;  // a forgotten scene is no failed attempt
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local());
    EXPECT_GT(a.not_found, 0);
    EXPECT_GE(a.puts, 2);
    // One upload a forgetting however many tiles found the scene gone at once.
    EXPECT_LE(a.puts, 1 + a.forgets);
    EXPECT_EQ(r->servers[0].uploads, a.puts);
    EXPECT_EQ(r->retries, 0);
    EXPECT_EQ(r->servers[0].failures, 0);
}

TEST(SceneUpload, AServerThatForgetsAtOnceEveryTimeIsBounded) {
    FakeSceneServer::Options amnesiac;
    amnesiac.amnesiac = true;
    FakeSceneServer a(amnesiac);
    DistributedOptions o = over({a.url()}, 64);  // one tile
    o.retries = 2;
    const auto r = render_distributed(kScene, o);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("forgot the scene again"), std::string::npos)
        << r.error().message;
    // Three attempts, each after at most three uploads (the first's, and two again).
    EXPECT_LE(a.puts, 1 + 3 * 3);
    EXPECT_LE(a.tiles_by_id, 3 * 3);
}

TEST(SceneUpload, ASceneNotKeptIsSentWithEachTile) {
    FakeSceneServer::Options full;
    full.keep = false;
    FakeSceneServer a(full);
    const auto r = render_distributed(kScene, over({a.url()}));
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local());
    EXPECT_EQ(a.tiles_by_id, 0);
    EXPECT_EQ(a.tiles_with_body, r->tiles);
    EXPECT_EQ(a.puts, 1);
}

TEST(SceneUpload, PfmTilesOverKeptScenesAreTheLocalBytes) {
    FakeSceneServer a, b;
    DistributedOptions o = over({a.url(), b.url()}, 12);
    o.format = ImageFormat::pfm;
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local(ImageFormat::pfm));
}

TEST(Builds, MixedBuildsAreRefusedNamingTheServers) {
    FakeSceneServer::Options one, two;
    one.build = "one";
    two.build = "two";
    FakeSceneServer a(one), b(two);
    const auto r = render_distributed(kScene, over({a.url(), b.url()}));
    ASSERT_FALSE(r.has_value());
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("different builds"), std::string::npos) << m;
    EXPECT_NE(m.find(a.url()), std::string::npos) << m;
    EXPECT_NE(m.find(b.url()), std::string::npos) << m;
    EXPECT_NE(m.find("build one"), std::string::npos) << m;
    EXPECT_NE(m.find("build two"), std::string::npos) << m;
    EXPECT_NE(m.find("--allow-mixed-builds"), std::string::npos) << m;
    EXPECT_EQ(a.tiles_by_id + b.tiles_by_id, 0);  // refused before any tile
}

TEST(Builds, MixedBuildsAreStitchedWhenAllowed) {
    FakeSceneServer::Options one, two;
    one.build = "one";
    two.build = "two";
    FakeSceneServer a(one), b(two);
    DistributedOptions o = over({a.url(), b.url()});
    o.allow_mixed_builds = true;
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->image, local());
    EXPECT_EQ(r->servers[0].build, "one");
    EXPECT_EQ(r->servers[1].build, "two");
}

TEST(Builds, ReplicasOfDifferentBuildsBehindOneUrlAreCaughtPerAnswer) {
    FakeSceneServer::Options balancer;
    balancer.tile_build = "another";  // the scene's answers from one replica, tiles another's
    FakeSceneServer a(balancer);
    const auto r = render_distributed(kScene, over({a.url()}));
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().message.find("build fake"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("build another"), std::string::npos) << r.error().message;
}

TEST(SceneSize, ServersThatDisagreeAreRefusedNamingThem) {
    FakeSceneServer::Options wide;
    wide.width = 64;
    FakeSceneServer a, b(wide);
    const auto r = render_distributed(kScene, over({a.url(), b.url()}));
    ASSERT_FALSE(r.has_value());
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("disagree on the scene's size: " + a.url() + " says 40x32, " + b.url() +
                     " says 64x32"),
              std::string::npos)
        << m;
}

TEST(SceneSize, ComesFromTheServersAndBoundsTheRegion) {
    FakeSceneServer a;
    DistributedOptions o = over({a.url()});
    int seen_width = 0, seen_height = 0;
    o.choose_region = [&](int w, int h) -> Expected<std::optional<Region>, std::string> {
        seen_width = w;
        seen_height = h;
        return std::optional<Region>(Region{0, 0, w, h});
    };
    const auto r = render_distributed(kScene, o);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(seen_width, 40);
    EXPECT_EQ(seen_height, 32);
    EXPECT_EQ(r->width, 40);
    EXPECT_EQ(r->height, 32);

    DistributedOptions outside = over({a.url()});
    outside.region = Region{30, 0, 20, 10};
    const auto refused = render_distributed(kScene, outside);
    ASSERT_FALSE(refused.has_value());
    EXPECT_TRUE(refused.error().usage);
    EXPECT_NE(refused.error().message.find("outside the 40x32 image"), std::string::npos)
        << refused.error().message;
}

TEST(SceneUpload, AnInvalidSceneIsRefusedAtItsUpload) {
    FakeSceneServer a;
    const auto r = render_distributed(R"({"image": {"width": -1}})", over({a.url()}));
    ASSERT_FALSE(r.has_value());
    EXPECT_TRUE(r.error().invalid_scene);
    EXPECT_EQ(a.tiles_by_id + a.tiles_with_body, 0);
}

}  // namespace
}  // namespace tessera::client
