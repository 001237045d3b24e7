// The servers' warnings of a scene (their scene answers' "warnings", docs/http-api.md
// "Warnings") reach DistributedResult::warnings: each once, however many servers said it,
// from real servers and from fakes that say different things or odd JSON.
#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "fake_scene_server.h"
#include "local_server.h"
#include "tessera/client/distributed.h"

namespace tessera::client {
namespace {

using test::FakeSceneServer;

// A ground sphere and a pyramid whose side faces name a normal of zero length (OBJ line 7).
std::string warned_scene() {
    const std::string obj =
        "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\nvn 0 1 0\nvn 0 0 0\n"
        "f 1//1 2//1 3//1 4//1\nf 1//2 5//2 2//2\nf 2//2 5//2 3//2\nf 3//1 5//1 4//1\n";
    const nlohmann::json scene = {{"image", {{"width", 16}, {"height", 12}}},
                                  {"camera", {{"position", {2, 2, 4}}, {"look_at", {0, 0.5, 0}}}},
                                  {"lights", {{{"type", "point"}, {"position", {-3, 5, 3}}}}},
                                  {"objects",
                                   {{{"type", "sphere"}, {"center", {0, -100, 0}}, {"radius", 99}},
                                    {{"type", "mesh"}, {"obj", obj}}}}};
    return scene.dump();
}

const std::string kPlain = R"({
  "image": {"width": 16, "height": 12},
  "camera": {"position": [0, 1, -5], "look_at": [0, 0, 0]},
  "lights": [{"type": "point", "position": [3, 5, -3]}],
  "objects": [{"type": "sphere", "center": [0, 0.5, 0], "radius": 1}]
})";

DistributedOptions over(std::vector<std::string> urls) {
    DistributedOptions o;
    o.servers = std::move(urls);
    o.tile_size = 8;
    o.retries = 1;
    return o;
}

TEST(ServerWarnings, TwoRealServersGiveTheModelsWarningOnce) {
    LocalServer a, b;
    const auto r = render_distributed(warned_scene(), over({a.url(), b.url()}));
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->warnings.size(), 1u);
    EXPECT_EQ(r->warnings[0].path, "/objects/1");
    EXPECT_TRUE(r->warnings[0].message.starts_with("line 7: ")) << r->warnings[0].message;
    EXPECT_NE(r->warnings[0].message.find("zero length"), std::string::npos);
    EXPECT_EQ(r->warnings_more, 0u);
    // Rendered again, the servers have it kept: their GET answers say the same, once.
    const auto again = render_distributed(warned_scene(), over({a.url(), b.url()}));
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(again->warnings.size(), 1u);
    const auto plain = render_distributed(kPlain, over({a.url()}));
    ASSERT_TRUE(plain) << plain.error().message;
    EXPECT_TRUE(plain->warnings.empty());
}

TEST(ServerWarnings, WhatServersSayDifferentlyIsMergedInTheOrderFirstSaid) {
    FakeSceneServer::Options one;
    one.warnings = R"([{"path": "/objects/0", "message": "first"}])";
    FakeSceneServer::Options two;
    // The same one again, a new one without a path, and items of no use (skipped).
    two.warnings = R"([{"path": "/objects/0", "message": "first"}, {"message": "second"},
                       7, {"path": "/x"}, {"message": 3}])";
    two.warnings_more = 4;
    FakeSceneServer a(one), b(two);
    // One server first, so that the order is known; then both.
    const auto first = render_distributed(kPlain, over({a.url()}));
    ASSERT_TRUE(first) << first.error().message;
    ASSERT_EQ(first->warnings.size(), 1u);
    const auto r = render_distributed(kPlain, over({a.url(), b.url()}));
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->warnings.size(), 2u);
    EXPECT_EQ(r->warnings[0].path, "/objects/0");
    EXPECT_EQ(r->warnings[0].message, "first");
    EXPECT_EQ(r->warnings[1].path, "");
    EXPECT_EQ(r->warnings[1].message, "second");
    EXPECT_EQ(r->warnings_more, 4u);
}

}  // namespace
}  // namespace tessera::client
