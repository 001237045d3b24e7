// The checks before any work: query parameters, the declared body size, the scene's kind, and
// each limit's message (which names the limit, its value and its flag).
#include "request_checks.h"

#include <gtest/gtest.h>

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
