// The checks before any work: query parameters, the declared body size, the scene's kind, and
// each limit's message (which names the limit, its value and its flag); the gate before
// routing (Host, Origin, tokens) and the errors that must not leak.
#include "request_checks.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <regex>

#include "origin_check.h"
#include "tessera/scene_json.h"
#include "tessera/work_estimate.h"
#include "tokens.h"

namespace tessera::server {
namespace {

TEST(RequestChecks, QueryDefaultsToAWholePng) {
    const auto q = parse_render_query({});
    ASSERT_TRUE(q);
    EXPECT_EQ(q->format, ImageFormat::png);
    EXPECT_FALSE(q->region);
}

TEST(RequestChecks, QueryReadsFormatAndRegion) {
    const auto q = parse_render_query({{"format", "pfm"}, {"region", "1,2,30,40"}});
    ASSERT_TRUE(q);
    EXPECT_EQ(q->format, ImageFormat::pfm);
    ASSERT_TRUE(q->region);
    EXPECT_EQ(*q->region, (Region{1, 2, 30, 40}));
}

TEST(RequestChecks, QueryRefusals) {
    for (const QueryParams& params :
         {QueryParams{{"format", "jpg"}}, QueryParams{{"region", ""}},
          QueryParams{{"region", "1,2,3,4,5"}}, QueryParams{{"region", "0,0,1,1x"}},
          QueryParams{{"region", "0,-1,1,1"}}, QueryParams{{"region", "0,0,1,0"}},
          QueryParams{{"region", "0,0,99999999999,1"}},
          QueryParams{{"format", "png"}, {"format", "png"}}, QueryParams{{"tile", "8"}}}) {
        const auto q = parse_render_query(params);
        ASSERT_FALSE(q) << params.begin()->first << "=" << params.begin()->second;
        EXPECT_EQ(q.error().status, 400);
        EXPECT_EQ(q.error().code, "bad_request");
    }
}

TEST(RequestChecks, ContentLength) {
    EXPECT_FALSE(check_content_length("", 10));
    EXPECT_FALSE(check_content_length("10", 10));
    const auto over = check_content_length("11", 10);
    ASSERT_TRUE(over);
    EXPECT_EQ(over->status, 413);
    EXPECT_EQ(over->message, "body of 11 bytes is over the limit of 10 bytes (--max-body-mb 0)");
    EXPECT_EQ(check_content_length("99999999999999999999999", 10)->status, 413);
    EXPECT_EQ(check_content_length("-1", 10)->status, 400);
    EXPECT_EQ(check_content_length("1e3", 10)->status, 400);
}

Scene scene_of(int width, int height) {
    Scene s;
    s.image = {width, height};
    return s;
}

TEST(RequestChecks, PixelLimitMessageNamesTheLimitAndItsFlag) {
    const auto refused = check_limits(scene_of(5000, 4000), {}, Limits{});
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 413);
    EXPECT_EQ(refused->code, "over_limit");
    EXPECT_EQ(refused->message,
              "image of 20000000 pixels is over the limit of 16000000 (--max-pixels)");
    EXPECT_EQ(refused->path, "/image");
    EXPECT_FALSE(check_limits(scene_of(4000, 4000), {}, Limits{}));
}

TEST(RequestChecks, ARegionCountsItsOwnPixels) {
    RenderQuery q;
    q.region = Region{0, 0, 100, 100};
    EXPECT_FALSE(check_limits(scene_of(100000, 100000), q, Limits{}));
    Limits small;
    small.max_pixels = 9999;
    const auto refused = check_limits(scene_of(100, 100), q, small);
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->message, "region of 10000 pixels is over the limit of 9999 (--max-pixels)");
}

TEST(RequestChecks, SampleDepthAndTriangleLimits) {
    Scene s = scene_of(10, 10);
    s.render.samples = 4097;
    EXPECT_EQ(check_limits(s, {}, Limits{})->message,
              "/render/samples: 4097 samples per pixel is over the limit of 4096 (--max-samples)");
    s.render.samples = 4;
    s.render.adaptive = AdaptiveSpec{0.01, 5000};
    EXPECT_EQ(check_limits(s, {}, Limits{})->path, "/render/adaptive/max_samples");
    s.render.adaptive.reset();
    s.lights.push_back(PointLight{});
    s.lights.push_back(RectLight{{}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, 1, 5000});
    EXPECT_EQ(check_limits(s, {}, Limits{})->path, "/lights/1/samples");
    s.lights.clear();
    s.render.max_depth = 40;
    EXPECT_EQ(check_limits(s, {}, Limits{})->message,
              "/render/max_depth: 40 is over the limit of 32 (--max-depth)");
    s.render.max_depth = 5;
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.triangles.assign(11, Index3{0, 1, 2});
    s.objects.push_back(mesh);
    Limits limits;
    limits.max_triangles = 10;
    EXPECT_EQ(check_limits(s, {}, limits)->message,
              "/objects: 11 triangles is over the limit of 10 (--max-triangles)");
    limits.max_triangles = 11;
    EXPECT_FALSE(check_limits(s, {}, limits));
}

TEST(RequestChecks, QueryReadsAKeptSceneId) {
    const std::string id(64, 'a');
    const auto q = parse_render_query({{"scene", id}, {"region", "0,0,4,4"}});
    ASSERT_TRUE(q);
    EXPECT_EQ(q->scene, id);
    for (const std::string& bad : {std::string(63, 'a'), std::string(64, 'A'), std::string()}) {
        const auto refused = parse_render_query({{"scene", bad}});
        ASSERT_FALSE(refused) << bad;
        EXPECT_EQ(refused.error().code, "bad_scene_id");
    }
}

// A kept scene is checked by what was kept of it (its cost), with the answers of the scene.
TEST(RequestChecks, AKeptSceneMeetsTheRegionLimitsOfItsScene) {
    const auto scene = parse_valid_scene(
        R"({"image": {"width": 200, "height": 100}, "render": {"samples": 4},
            "lights": [{"type": "point", "position": [0, 5, -5]}],
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})");
    ASSERT_TRUE(scene);
    const SceneCost cost = scene_cost(scene->scene());
    EXPECT_EQ(cost.image.width, 200);
    EXPECT_EQ(cost.rays_per_pixel, worst_case_rays(scene->scene(), 1));
    Limits limits;
    limits.max_pixels = 1000;
    limits.max_rays = 3000 * cost.rays_per_pixel;
    RenderQuery whole, small, wide;
    small.region = Region{0, 0, 10, 10};
    wide.region = Region{0, 0, 200, 5};
    for (const RenderQuery& q : {whole, small, wide}) {
        const auto kept = check_region_limits(cost, q, limits);
        const auto sent = check_limits(scene->scene(), q, limits);
        ASSERT_EQ(kept.has_value(), sent.has_value());
        if (kept) {
            EXPECT_EQ(kept->message, sent->message);
        }
    }
    EXPECT_TRUE(check_region_limits(cost, whole, limits));
    EXPECT_FALSE(check_region_limits(cost, small, limits));
    limits.max_rays = 999 * cost.rays_per_pixel;  // the region's 1000 pixels: over
    RenderQuery thousand;
    thousand.region = Region{0, 0, 100, 10};
    EXPECT_EQ(check_region_limits(cost, thousand, limits)->code, "over_limit");

    auto request = check_kept_render_request(small, nullptr, cost, Transfer::linear, limits);
    ASSERT_TRUE(request);
    EXPECT_EQ(request->region, (Region{0, 0, 10, 10}));
    EXPECT_EQ(request->transfer, Transfer::linear);
    RenderQuery outside;
    outside.region = Region{195, 0, 10, 10};
    outside.region_text = "195,0,10,10";
    const auto refused = check_kept_render_request(outside, nullptr, cost, Transfer::srgb, limits);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().message, "region=195,0,10,10: outside the 200x100 image");
}

TEST(RequestChecks, RegionMustLieInsideTheImage) {
    RenderQuery q;
    q.region = Region{600, 0, 41, 10};
    q.region_text = "600,0,41,10";
    const auto refused = check_region(q, ImageSpec{640, 480});
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400);
    EXPECT_EQ(refused->message, "region=600,0,41,10: outside the 640x480 image");
    q.region = Region{600, 0, 40, 480};
    EXPECT_FALSE(check_region(q, ImageSpec{640, 480}));
}

TEST(RequestChecks, SceneKindByContentTypeElseSniffed) {
    const std::string nff = "s 0 0 0 1\n";
    EXPECT_TRUE(parse_scene_body(nff, "text/x-nff"));
    EXPECT_TRUE(parse_scene_body(nff, "Text/X-NFF; charset=utf-8"));
    EXPECT_TRUE(parse_scene_body(nff, ""));
    EXPECT_TRUE(parse_scene_body(nff, "text/plain"));
    EXPECT_EQ(parse_scene_body(nff, "application/json").error().code, "malformed_json");
    EXPECT_TRUE(parse_scene_body("{\"objects\": []}", "text/plain"));
    EXPECT_EQ(parse_scene_body("{\"objects\": []}", "text/x-nff").error().status, 400);
}

// cpp-httplib drops a repeated identical key=value and empty parameters before the handler
// sees its parameters, so the text of the query is checked as well.
TEST(RequestChecks, QueryTextRefusesRepeatsAndEmptyParameters) {
    EXPECT_FALSE(check_query_text("/v1/render"));
    EXPECT_FALSE(check_query_text("/v1/render?format=png&region=0,0,1,1"));
    for (const char* target :
         {"/v1/render?region=0,0,1,1&region=0,0,1,1", "/v1/render?format=png&format=png",
          "/v1/render?&&&", "/v1/render?=", "/v1/render?", "/v1/render?format=png&"}) {
        const auto refused = check_query_text(target);
        ASSERT_TRUE(refused) << target;
        EXPECT_EQ(refused->status, 400) << target;
        EXPECT_EQ(refused->code, "bad_request");
    }
    EXPECT_EQ(check_query_text("/v1/render?format=png&format=png")->message, "format given twice");
}

// Codings cpp-httplib would pass on undecoded (as if there were none) are refused.
TEST(RequestChecks, OnlyTheCodingsThatAreDecodedAreTaken) {
    for (const char* encoding : {"", "identity", "gzip", "deflate", "br"})
        EXPECT_FALSE(check_codings(encoding, "")) << encoding;
    for (const char* encoding : {"compress", "x-bogus", "gzip, gzip", "GZIP", "x-gzip"}) {
        const auto refused = check_codings(encoding, "");
        ASSERT_TRUE(refused) << encoding;
        EXPECT_EQ(refused->status, 415);
        EXPECT_EQ(refused->code, "unsupported_encoding");
    }
    EXPECT_FALSE(check_codings("", "chunked"));
    EXPECT_FALSE(check_codings("", "Chunked"));
    for (const char* transfer : {"gzip, chunked", "xchunked", "chunked;x", "identity"}) {
        const auto refused = check_codings("", transfer);
        ASSERT_TRUE(refused) << transfer;
        EXPECT_EQ(refused->status, 400);
    }
}

}  // namespace
}  // namespace tessera::server

// The gate before routing (origin_check.h, tokens.h) and the errors that must not leak.

namespace tessera::server {
namespace {

TEST(RequestGate, LoopbackHostsOnlyUnlessAllowed) {
    for (const char* host : {"127.0.0.1", "127.0.0.1:8080", "localhost", "LOCALHOST:1",
                             "127.1.2.3:9", "[::1]", "[::1]:8080", ""}) {
        EXPECT_FALSE(check_host(host, {})) << host;
    }
    for (const char* host :
         {"evil.example", "evil.example:8080", "127.0.0.1.evil.example", "localhost.evil.example",
          "128.0.0.1", "127.0.0", "[::2]:80", "10.0.0.1"}) {
        const auto refused = check_host(host, {});
        ASSERT_TRUE(refused) << host;
        EXPECT_EQ(refused->status, 400);
        EXPECT_EQ(refused->code, "bad_host");
        EXPECT_EQ(refused->message.find("evil"), std::string::npos) << "quotes the Host";
    }
    EXPECT_FALSE(check_host("Render.Example:8080", {"render.example"}));
    EXPECT_TRUE(check_host("other.example", {"render.example"}));
    EXPECT_TRUE(is_loopback_address("127.0.0.1"));
    EXPECT_TRUE(is_loopback_address("::1"));
    EXPECT_TRUE(is_loopback_address("localhost"));
    EXPECT_FALSE(is_loopback_address("0.0.0.0"));
    EXPECT_FALSE(is_loopback_address("::"));
    EXPECT_FALSE(is_loopback_address("192.168.1.2"));
}

TEST(RequestGate, CrossSiteChangesAreRefused) {
    const auto refused = [](const char* method, const char* origin, const char* site,
                            const char* host) {
        const auto e = check_origin(method, origin, site, host);
        if (e) {
            EXPECT_EQ(e->status, 403);
            EXPECT_EQ(e->code, "cross_origin");
        }
        return e.has_value();
    };
    // Tools (no Origin, no Sec-Fetch-Site) and this server's own page pass.
    EXPECT_FALSE(refused("POST", "", "", "127.0.0.1:8080"));
    EXPECT_FALSE(refused("POST", "http://127.0.0.1:8080", "same-origin", "127.0.0.1:8080"));
    EXPECT_FALSE(refused("DELETE", "http://localhost:8080", "", "localhost:8080"));
    EXPECT_FALSE(refused("POST", "http://render.example", "", "render.example"));
    EXPECT_FALSE(refused("POST", "https://render.example", "", "render.example"));
    EXPECT_FALSE(refused("POST", "http://render.example", "", "render.example:80"));
    EXPECT_FALSE(refused("POST", "", "none", "x"));
    // Other origins, "null", and a browser that says cross-site or same-site.
    EXPECT_TRUE(refused("POST", "http://evil.example", "", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("POST", "http://127.0.0.1:3000", "", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("POST", "http://localhost:8080", "", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("PUT", "null", "", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("PATCH", "file://", "", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("DELETE", "http://127.0.0.1:8080", "cross-site", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("POST", "", "cross-site", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("POST", "", "same-site", "127.0.0.1:8080"));
    EXPECT_TRUE(refused("POST", "http://127.0.0.1:8080", "", ""));
    // Reads are not refused here: they change nothing, and a browser does not let another
    // origin read their answers.
    EXPECT_FALSE(refused("GET", "http://evil.example", "cross-site", "127.0.0.1:8080"));
}

TEST(RequestGate, TokensFromAFileComparedByDigest) {
    const std::string path = ::testing::TempDir() + "/tokens.txt";
    {
        std::ofstream out(path);
        out << "# the team\n\n  alpha-token  \n\tbeta-token\n   # indented comment\n";
    }
    const auto tokens = TokenSet::load(path);
    ASSERT_TRUE(tokens) << tokens.error();
    EXPECT_EQ(tokens->size(), 2u);
    const auto alpha = tokens->check("Bearer alpha-token");
    ASSERT_TRUE(alpha);
    EXPECT_EQ(alpha->owner, hex(sha256("alpha-token")));
    EXPECT_EQ(alpha->fingerprint, alpha->owner.substr(0, 8));
    ASSERT_TRUE(tokens->check("bearer beta-token"));
    EXPECT_NE(tokens->check("Bearer beta-token")->owner, alpha->owner);
    for (const char* wrong : {"", "Bearer", "Bearer ", "Bearer alpha-toke", "Bearer alpha-tokenx",
                              "Basic alpha-token", "alpha-token", "Bearer # the team"}) {
        EXPECT_FALSE(tokens->check(wrong)) << wrong;
    }
    // SHA-256 itself (FIPS 180-2's "abc").
    EXPECT_EQ(hex(sha256("abc")),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");

    {
        std::ofstream out(path);
        out << "# nothing but comments\n\n";
    }
    const auto empty = TokenSet::load(path);
    ASSERT_FALSE(empty);
    EXPECT_NE(empty.error().find(path), std::string::npos);
    const auto missing = TokenSet::load(path + ".missing");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().find(path + ".missing"), std::string::npos);
}

TEST(ApiErrors, InternalErrorsNameAnIdNotTheirCause) {
    ::testing::internal::CaptureStderr();
    const ApiError e = internal("std::filesystem::filesystem_error: /home/secret/file: denied");
    const std::string log = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(e.status, 500);
    EXPECT_EQ(e.code, "internal");
    EXPECT_EQ(e.message.find("secret"), std::string::npos) << e.message;
    EXPECT_EQ(e.message.find("filesystem"), std::string::npos) << e.message;
    std::smatch id;
    ASSERT_TRUE(std::regex_search(e.message, id, std::regex("internal error ([0-9a-f]{8})")))
        << e.message;
    // The operator finds the cause under the same id.
    EXPECT_NE(log.find(id[1].str()), std::string::npos) << log;
    EXPECT_NE(log.find("/home/secret/file"), std::string::npos) << log;
    EXPECT_NE(internal("x").message, internal("x").message);  // each its own id
}

TEST(ApiErrors, MultipleRangesAndMissingTokens) {
    const ApiError ranges = multiple_ranges(2730);
    EXPECT_EQ(ranges.status, 416);
    EXPECT_EQ(ranges.code, "bad_range");
    EXPECT_NE(ranges.message.find("2730"), std::string::npos);
    const ApiError missing = unauthorized(false);
    EXPECT_EQ(missing.status, 401);
    EXPECT_EQ(missing.code, "unauthorized");
    EXPECT_TRUE(missing.authenticate);
    EXPECT_NE(unauthorized(true).message, missing.message);
}

}  // namespace
}  // namespace tessera::server

namespace tessera::server {
namespace {

// The issue's scene: a mirror that is also fully transparent, no weight cut-off, depth 30:
// every hit branches into two rays of full weight, 2^30 rays a camera sample.
std::string doubling_scene(int size, int samples) {
    return R"({"image": {"width": )" + std::to_string(size) + R"(, "height": )" +
           std::to_string(size) + R"(}, "render": {"samples": )" + std::to_string(samples) +
           R"(, "max_depth": 30, "min_weight": 0},
        "materials": {"m": {"diffuse": 0, "reflectivity": 1, "transparency": 1, "ior": 1}},
        "lights": [{"type": "point", "position": [0, 5, 0]}],
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "m"},
                    {"type": "plane", "point": [0, 1, 0], "normal": [0, 1, 0], "material": "m"}]})";
}

TEST(RequestChecks, WorstCaseRaysOverTheLimitAreRefusedNamingTheFlag) {
    const auto big = parse_scene_body(doubling_scene(64, 4), "application/json");
    ASSERT_TRUE(big) << big.error().message;
    const auto refused = check_limits(big->scene(), {}, Limits{});
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 413);
    EXPECT_EQ(refused->code, "over_limit");
    EXPECT_NE(refused->message.find("(--max-rays)"), std::string::npos) << refused->message;
    EXPECT_NE(refused->message.find("over the limit of 1e+11"), std::string::npos)
        << refused->message;
    // The estimate is in the message: 64 x 64 pixels x 4 samples x a tree of 2^31 rays or more.
    const double rays = worst_case_rays(big->scene(), 64 * 64);
    EXPECT_GE(rays, 64.0 * 64 * 4 * 2147483647.0);
    char estimate[32];
    std::snprintf(estimate, sizeof estimate, "up to %.3g rays", rays);
    EXPECT_NE(refused->message.find(estimate), std::string::npos) << refused->message;

    // Under a lower limit even one pixel is refused; under a higher one it passes.
    const auto one = parse_scene_body(doubling_scene(1, 1), "application/json");
    ASSERT_TRUE(one);
    Limits low;
    low.max_rays = 1e9;
    EXPECT_TRUE(check_limits(one->scene(), {}, low));
    low.max_rays = 1e12;
    EXPECT_FALSE(check_limits(one->scene(), {}, low));
}

TEST(RequestChecks, EveryExampleSceneIsUnderTheDefaultRayLimit) {
    for (const char* name : {"glass.json", "mesh-obj.json", "minimal.json", "seed-classic.json",
                             "soft-shadows.json", "whitted.json"}) {
        std::ifstream in(std::string(TESSERA_SCENES_DIR) + "/" + name);
        const std::string text((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        ASSERT_FALSE(text.empty()) << name;
        const auto scene = parse_scene_body(text, "application/json");
        ASSERT_TRUE(scene) << name << ": " << scene.error().message;
        EXPECT_FALSE(check_limits(scene->scene(), {}, Limits{})) << name;
    }
}

}  // namespace
}  // namespace tessera::server
