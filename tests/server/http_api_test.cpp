// The routes and status codes of docs/http-api.md, through a real server and client:
// rendering at once, the service endpoints, errors, limits, and a client that goes away.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "charts.h"
#include "tessera/image_io.h"
#include "tessera/scene_json.h"
#include "test_server.h"

namespace tessera::server::test {
namespace {

using nlohmann::json;

TEST(HttpApi, HealthzAnswers200) {
    TestServer server;
    auto res = server.client().Get("/healthz");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(json::parse(res->body)["status"], "ok");
}

TEST(HttpApi, ReadyzAnswers200UntilTheDrainThen503WithRetryAfter) {
    TestServer server;
    auto res = server.client().Get("/readyz");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    server.api().begin_drain();
    res = server.client().Get("/readyz");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 503);
    EXPECT_TRUE(res->has_header("Retry-After"));
    EXPECT_EQ(error_of(res)["code"], "draining");
    // The process still runs.
    res = server.client().Get("/healthz");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
}

TEST(HttpApi, DrainingRefusesNewRendersAndJobsWith503) {
    TestServer server;
    server.api().begin_drain();
    for (const char* route : {"/v1/render", "/v1/jobs"}) {
        auto res = server.client().Post(route, sphere_scene(8, 8), "application/json");
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 503) << route;
        EXPECT_TRUE(res->has_header("Retry-After")) << route;
        EXPECT_EQ(error_of(res)["code"], "draining") << route;
    }
}

TEST(HttpApi, RootServesTheWebPageUnderAStrictPolicy) {
    TestServer server;
    auto res = server.client().Get("/");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_NE(res->body.find("<html"), std::string::npos);
    EXPECT_NE(res->body.find("src=\"/app.js\""), std::string::npos);
    const std::string policy = res->get_header_value("Content-Security-Policy");
    for (const char* part :
         {"default-src 'self'", "script-src 'self'",
          "img-src 'self' blob: data:", "connect-src 'self'", "frame-ancestors 'none'"}) {
        EXPECT_NE(policy.find(part), std::string::npos) << part;
    }
    EXPECT_EQ(policy.find("unsafe-inline"), std::string::npos);
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-cache");
    EXPECT_FALSE(res->get_header_value("ETag").empty());
    // No inline script: every <script> names its file.
    EXPECT_EQ(res->body.find("<script>"), std::string::npos);
}

TEST(HttpApi, ThePagesFilesAreServedFromTheBinaryWithTheirTypes) {
    TestServer server;
    auto c = server.client();
    const std::vector<std::pair<std::string, std::string>> files = {
        {"/app.js", "text/javascript; charset=utf-8"},
        {"/editor.js", "text/javascript; charset=utf-8"},
        {"/json-text.js", "text/javascript; charset=utf-8"},
        {"/chart.js", "text/javascript; charset=utf-8"},
        {"/style.css", "text/css; charset=utf-8"},
        {"/favicon.svg", "image/svg+xml"}};
    for (const auto& [path, type] : files) {
        auto res = c.Get(path);
        ASSERT_TRUE(res) << path;
        EXPECT_EQ(res->status, 200) << path;
        EXPECT_EQ(res->get_header_value("Content-Type"), type) << path;
        EXPECT_EQ(res->get_header_value("X-Content-Type-Options"), "nosniff") << path;
        EXPECT_FALSE(res->body.empty()) << path;
        // Revalidation: the same ETag is a 304 without a body.
        const std::string etag = res->get_header_value("ETag");
        ASSERT_FALSE(etag.empty()) << path;
        auto again = c.Get(path, {{"If-None-Match", etag}});
        ASSERT_TRUE(again) << path;
        EXPECT_EQ(again->status, 304) << path;
        EXPECT_TRUE(again->body.empty()) << path;
        auto other = c.Get(path, {{"If-None-Match", "\"stale\""}});
        ASSERT_TRUE(other) << path;
        EXPECT_EQ(other->status, 200) << path;
    }
    // Only the listed files: nothing else of the directory, no way up.
    for (const char* path : {"/index.html", "/package.json", "/app.js/", "/appXjs", "/../app.js"}) {
        auto res = c.Get(path);
        ASSERT_TRUE(res) << path;
        EXPECT_EQ(res->status, 404) << path;
    }
    auto head = c.Head("/app.js");
    ASSERT_TRUE(head);
    EXPECT_EQ(head->status, 200);
    EXPECT_TRUE(head->body.empty());
    auto post = c.Post("/app.js", "x", "text/plain");
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 405);
}

TEST(HttpApi, SpeedAccuracyChartIs404WithTheErrorShapeWithoutData) {
    ServerOptions options = test_options();
    options.charts_dir = "";  // TestServer loads nothing: the route has no data
    TestServer server(options);
    auto res = server.client().Get("/v1/charts/speed-accuracy");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 404);
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    EXPECT_EQ(error_of(res)["code"], "not_found");
    EXPECT_NE(error_of(res)["message"].get<std::string>().find("no benchmark data yet"),
              std::string::npos);
}

TEST(HttpApi, SpeedAccuracyChartServesTheChartsDirectorysFile) {
    ServerOptions options = test_options();
    options.charts_dir = TESSERA_CHARTS_FIXTURE_DIR;
    TestServer server(options);
    auto res = server.client().Get("/v1/charts/speed-accuracy");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    const json data = json::parse(res->body);
    ASSERT_TRUE(data["scenes"].is_array());
    EXPECT_EQ(data["scenes"][0]["scene"], "soft-shadows");
    // The order the bench wrote is kept.
    EXPECT_EQ(data["scenes"][0]["curves"][0]["method"], "random");
}

TEST(Charts, AMissingFileIsNoErrorButAnUnreadableDirectoryIs) {
    const auto empty = load_charts(TESSERA_SCENES_DIR);  // a directory without the file
    ASSERT_TRUE(empty);
    EXPECT_TRUE(empty->speed_accuracy.empty());
    EXPECT_NE(empty->missing.find("speed-accuracy.json does not exist"), std::string::npos);
    const auto missing = load_charts("/nonexistent/charts");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().find("/nonexistent/charts"), std::string::npos);
}

TEST(HttpApi, ExamplesAreTheValidScenesOfTheScenesDirectoryByName) {
    TestServer server;
    auto res = server.client().Get("/v1/examples");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    const json examples = json::parse(res->body);
    ASSERT_TRUE(examples.is_object());
    for (const char* name : {"whitted", "glass", "minimal", "soft-shadows", "mesh-obj"}) {
        ASSERT_TRUE(examples.contains(name)) << name;
        EXPECT_TRUE(examples[name].is_object()) << name;
        // Each is a scene the server itself takes.
        EXPECT_TRUE(parse_scene(examples[name].dump())) << name;
    }
}

TEST(HttpApi, UnknownRouteIs404WithTheErrorBody) {
    TestServer server;
    for (const char* path : {"/nope", "/v1", "/v1/render/", "/v1/jobs/x/y", "/v1/jobs//image"}) {
        auto res = server.client().Get(path);
        ASSERT_TRUE(res) << path;
        EXPECT_EQ(res->status, 404) << path;
        EXPECT_EQ(res->get_header_value("Content-Type"), "application/json") << path;
        EXPECT_EQ(error_of(res)["code"], "not_found") << path;
    }
}

TEST(HttpApi, UnknownJobIs404OnEveryJobRoute) {
    TestServer server;
    auto c = server.client();
    std::vector<httplib::Result> answers;
    answers.push_back(c.Get("/v1/jobs/0123"));
    answers.push_back(c.Get("/v1/jobs/0123/image"));
    answers.push_back(c.Get("/v1/jobs/0123/events"));
    answers.push_back(c.Delete("/v1/jobs/0123"));
    for (const auto& res : answers) {
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 404);
        EXPECT_EQ(error_of(res)["code"], "not_found");
    }
}

TEST(HttpApi, WrongMethodIs405WithAllow) {
    TestServer server;
    auto c = server.client();
    struct Case {
        httplib::Result res;
        std::string allow;
    };
    std::vector<Case> cases;
    cases.push_back({c.Get("/v1/render"), "POST"});
    cases.push_back({c.Put("/v1/render", "{}", "application/json"), "POST"});
    cases.push_back({c.Post("/healthz", "", "text/plain"), "GET, HEAD"});
    cases.push_back({c.Delete("/metrics"), "GET, HEAD"});
    cases.push_back({c.Patch("/v1/jobs/abc", "{}", "application/json"), "GET, HEAD, DELETE"});
    cases.push_back({c.Post("/v1/jobs/abc/events", "", "text/plain"), "GET"});
    for (const Case& k : cases) {
        ASSERT_TRUE(k.res);
        EXPECT_EQ(k.res->status, 405);
        EXPECT_EQ(k.res->get_header_value("Allow"), k.allow);
        EXPECT_EQ(error_of(k.res)["code"], "method_not_allowed");
    }
}

TEST(HttpApi, OptionsNamesTheMethodsOfARoute) {
    TestServer server;
    auto res = server.client().Options("/v1/render");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 204);
    EXPECT_EQ(res->get_header_value("Allow"), "POST, OPTIONS");
}

TEST(HttpApi, RenderAnswersAPngWithTimeRaysAndSamples) {
    TestServer server;
    auto res = server.client().Post("/v1/render", sphere_scene(40, 30, 2), "application/json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(res->get_header_value("Content-Length"), std::to_string(res->body.size()));
    EXPECT_EQ(png_size(res->body), std::make_pair(40, 30));
    EXPECT_GE(std::stod(res->get_header_value("X-Render-Ms")), 0.0);
    EXPECT_EQ(res->get_header_value("X-Samples"), std::to_string(40 * 30 * 2));
    EXPECT_GE(std::stoull(res->get_header_value("X-Rays")), 40u * 30u * 2u);
}

TEST(HttpApi, RenderAnswersAPfmOnAsk) {
    TestServer server;
    auto res =
        server.client().Post("/v1/render?format=pfm", sphere_scene(20, 10), "application/json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "image/x-portable-floatmap");
    const auto image = decode_pfm(res->body);
    ASSERT_TRUE(image) << image.error();
    EXPECT_EQ(image->width(), 20);
    EXPECT_EQ(image->height(), 10);
}

// Regions of every shape (inside one tile, across tile edges, a column, a row, the corner)
// give exactly the pixels of the whole image.
TEST(HttpApi, RegionAnswersAreBitIdenticalToTheWholeImage) {
    TestServer server;
    const std::string scene = sphere_scene(97, 71, 3);
    auto whole_res = server.client().Post("/v1/render?format=pfm", scene, "application/json");
    ASSERT_TRUE(whole_res);
    ASSERT_EQ(whole_res->status, 200);
    const auto whole = decode_pfm(whole_res->body);
    ASSERT_TRUE(whole);
    const std::vector<Region> regions = {{0, 0, 97, 71}, {5, 7, 11, 13}, {30, 20, 40, 35},
                                         {96, 0, 1, 71}, {0, 70, 97, 1}, {64, 64, 33, 7}};
    for (const Region& r : regions) {
        const std::string query = "region=" + std::to_string(r.x) + "," + std::to_string(r.y) +
                                  "," + std::to_string(r.width) + "," + std::to_string(r.height);
        auto pfm = server.client().Post(("/v1/render?format=pfm&" + query).c_str(), scene,
                                        "application/json");
        ASSERT_TRUE(pfm);
        ASSERT_EQ(pfm->status, 200) << query << " " << pfm->body;
        const auto part = decode_pfm(pfm->body);
        ASSERT_TRUE(part) << query;
        EXPECT_TRUE(*part == whole->crop(r)) << query;

        // PNG: the region's bytes are the PNG of the same pixels of the whole image.
        auto png = server.client().Post(("/v1/render?" + query).c_str(), scene, "application/json");
        ASSERT_TRUE(png);
        ASSERT_EQ(png->status, 200);
        const auto expected = encode_png(whole->crop(r), Transfer::srgb);
        EXPECT_EQ(png->body, std::string(expected.begin(), expected.end())) << query;
    }
}

TEST(HttpApi, HeadOfAJobImageHasItsHeadersWithoutTheBody) {
    TestServer server;
    const std::string id = submit_job(server, sphere_scene(16, 16));
    wait_job(server, id);
    auto get = server.client().Get(("/v1/jobs/" + id + "/image").c_str());
    auto head = server.client().Head(("/v1/jobs/" + id + "/image").c_str());
    ASSERT_TRUE(get);
    ASSERT_TRUE(head);
    EXPECT_EQ(head->status, 200);
    EXPECT_TRUE(head->body.empty());
    EXPECT_EQ(head->get_header_value("Content-Length"), std::to_string(get->body.size()));
    EXPECT_EQ(head->get_header_value("Content-Type"), "image/png");
}

TEST(HttpApi, MalformedJsonIs400WithLineAndColumn) {
    TestServer server;
    auto res = server.client().Post("/v1/render", "{\n  \"objects\": [,]\n}", "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    const json e = error_of(res);
    EXPECT_EQ(e["code"], "malformed_json");
    EXPECT_EQ(e["line"], 2);
    EXPECT_EQ(e["column"], 15);
    EXPECT_TRUE(e["message"].is_string());
    EXPECT_FALSE(e.contains("path"));
}

TEST(HttpApi, InvalidSceneIs422WithItsJsonPointer) {
    TestServer server;
    auto res =
        server.client().Post("/v1/render",
                             R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1},
                        {"type": "sphere", "center": [0, 0, 0], "radius": -2}]})",
                             "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 422);
    const json e = error_of(res);
    EXPECT_EQ(e["code"], "invalid_scene");
    EXPECT_EQ(e["path"], "/objects/1/radius");
    EXPECT_EQ(e["message"].get<std::string>().rfind("/objects/1/radius", 0), 0u);
}

constexpr const char* kNffScene =
    "v\nfrom 0 0 -4\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0.1\nresolution 16 12\n"
    "b 0.1 0.2 0.3\nl -3 4 -5\nf 0.9 0.4 0.2 1 0 0 0 1\ns 0 0 0 1\n";

TEST(HttpApi, NffBodyByContentTypeAndBySniffing) {
    TestServer server;
    for (const char* type : {"text/x-nff", "text/plain", "application/octet-stream"}) {
        auto res = server.client().Post("/v1/render", kNffScene, type);
        ASSERT_TRUE(res);
        ASSERT_EQ(res->status, 200) << type << ": " << res->body;
        EXPECT_EQ(png_size(res->body), std::make_pair(16, 12)) << type;
    }
    // No Content-Type at all: sniffed too.
    const std::string request = std::string("POST /v1/render HTTP/1.1\r\nHost: t\r\n") +
                                "Content-Length: " + std::to_string(std::strlen(kNffScene)) +
                                "\r\nConnection: close\r\n\r\n" + kNffScene;
    const std::string answer = raw_exchange(server.port(), request);
    EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer.substr(0, 300);
}

TEST(HttpApi, NffErrorsNameTheirLine) {
    TestServer server;
    auto res = server.client().Post("/v1/render", "s 0 0 0 -1\n", "text/x-nff");
    ASSERT_TRUE(res);
    EXPECT_TRUE(res->status == 400 || res->status == 422) << res->status;
    const json e = error_of(res);
    EXPECT_EQ(e["line"], 1) << res->body;
    EXPECT_FALSE(e.contains("path"));
}

TEST(HttpApi, AJsonContentTypeIsReadAsJsonEvenIfTheTextIsNff) {
    TestServer server;
    auto res = server.client().Post("/v1/render", kNffScene, "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    EXPECT_EQ(error_of(res)["code"], "malformed_json");
}

TEST(HttpApi, BadQueryParametersAre400NamingThem) {
    TestServer server;
    const std::string scene = sphere_scene(16, 16);
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"format=gif", "format=gif"},
        {"region=1,2,3", "region=1,2,3"},
        {"region=-1,0,4,4", "region=-1,0,4,4"},
        {"region=0,0,0,4", "region=0,0,0,4"},
        {"region=a,b,c,d", "region=a,b,c,d"},
        {"region=8,8,9,1", "outside the 16x16 image"},
        {"region=0,0,4,4&region=0,0,2,2", "region given twice"},
        {"size=4", "unknown query parameter 'size'"},
    };
    for (const auto& [query, mention] : cases) {
        auto res = server.client().Post(("/v1/render?" + query).c_str(), scene, "application/json");
        ASSERT_TRUE(res) << query;
        EXPECT_EQ(res->status, 400) << query;
        const json e = error_of(res);
        EXPECT_EQ(e["code"], "bad_request") << query;
        EXPECT_NE(e["message"].get<std::string>().find(mention), std::string::npos)
            << query << ": " << e["message"];
    }
}

// ---- Limits: each refused before any work, with 413 and the limit named ----

struct LimitCase {
    std::string scene;
    std::string query;
    std::string mention;
    std::string path;
};

void expect_limit(const TestServer& server, const LimitCase& k) {
    const double renders_before = metric(server, "tessera_rays_total");
    auto res = server.client().Post(("/v1/render" + k.query).c_str(), k.scene, "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 413) << k.mention << ": " << res->body;
    const json e = error_of(res);
    EXPECT_EQ(e["code"], "over_limit");
    EXPECT_NE(e["message"].get<std::string>().find(k.mention), std::string::npos) << e;
    if (!k.path.empty()) {
        EXPECT_EQ(e["path"], k.path);
    }
    // Nothing was traced.
    EXPECT_EQ(metric(server, "tessera_rays_total"), renders_before);
    // Jobs are refused the same way.
    auto job = server.client().Post(("/v1/jobs" + k.query).c_str(), k.scene, "application/json");
    ASSERT_TRUE(job);
    EXPECT_EQ(job->status, 413);
}

TEST(HttpApiLimits, PixelsOfTheImage) {
    TestServer server;
    expect_limit(server, {R"({"image": {"width": 5000, "height": 4000}, "objects": []})", "",
                          "image of 20000000 pixels is over the limit of 16000000 (--max-pixels)",
                          "/image"});
}

TEST(HttpApiLimits, PixelsOfARegionCountNotTheImage) {
    ServerOptions o = test_options();
    o.limits.max_pixels = 100;
    TestServer server(o);
    // A region within the limit of an image over it is rendered: that is what tiles are for.
    auto res = server.client().Post("/v1/render?region=0,0,10,10", sphere_scene(64, 64),
                                    "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200) << res->body;
    expect_limit(server, {sphere_scene(64, 64), "?region=0,0,11,10",
                          "region of 110 pixels is over the limit of 100 (--max-pixels)", ""});
}

TEST(HttpApiLimits, SamplesPerPixel) {
    TestServer server;
    expect_limit(server, {R"({"render": {"samples": 5000}, "objects": []})", "",
                          "5000 samples per pixel is over the limit of 4096 (--max-samples)",
                          "/render/samples"});
}

TEST(HttpApiLimits, AdaptiveMaximumSamples) {
    TestServer server;
    expect_limit(server,
                 {R"({"render": {"samples": 4, "adaptive": {"threshold": 0.01,
                                      "max_samples": 10000}}, "objects": []})",
                  "", "over the limit of 4096 (--max-samples)", "/render/adaptive/max_samples"});
}

TEST(HttpApiLimits, AreaLightSamples) {
    TestServer server;
    expect_limit(server, {R"({"lights": [{"type": "point", "position": [0, 1, 0]},
                                      {"type": "rect", "corner": [0, 2, 0], "edge_u": [1, 0, 0],
                                       "edge_v": [0, 0, 1], "samples": 9000}], "objects": []})",
                          "", "over the limit of 4096 (--max-samples)", "/lights/1/samples"});
}

TEST(HttpApiLimits, MaxDepth) {
    TestServer server;
    expect_limit(server, {R"({"render": {"max_depth": 33}, "objects": []})", "",
                          "33 is over the limit of 32 (--max-depth)", "/render/max_depth"});
}

TEST(HttpApiLimits, Triangles) {
    ServerOptions o = test_options();
    o.limits.max_triangles = 3;
    TestServer server(o);
    // A square polygon is 2 triangles; two of them are 4.
    const std::string square =
        R"({"type": "polygon", "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]})";
    auto fits = server.client().Post(
        "/v1/render", R"({"image": {"width": 8, "height": 8}, "objects": [)" + square + "]}",
        "application/json");
    ASSERT_TRUE(fits);
    EXPECT_EQ(fits->status, 200) << fits->body;
    expect_limit(server, {R"({"objects": [)" + square + "," + square + "]}", "",
                          "4 triangles is over the limit of 3 (--max-triangles)", "/objects"});
}

TEST(HttpApiLimits, BodySizeIsRefusedBeforeTheBodyIsRead) {
    ServerOptions o = test_options();
    o.limits.max_body_bytes = 1 << 20;
    TestServer server(o);
    // A terabyte announced, a few bytes sent: the answer comes without waiting for the rest.
    const std::string answer =
        raw_exchange(server.port(),
                     "POST /v1/render HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
                     "Content-Length: 1000000000000\r\n\r\n{\"objects\": [");
    ASSERT_EQ(answer.rfind("HTTP/1.1 413", 0), 0u) << answer.substr(0, 300);
    EXPECT_NE(answer.find("\"body_too_large\""), std::string::npos);
    EXPECT_NE(answer.find("--max-body-mb 1"), std::string::npos);
    // With Expect: 100-continue the client is told before it sends a byte of the body.
    const std::string expect =
        raw_exchange(server.port(),
                     "POST /v1/jobs HTTP/1.1\r\nHost: t\r\nContent-Length: 2000000\r\n"
                     "Expect: 100-continue\r\n\r\n");
    EXPECT_EQ(expect.rfind("HTTP/1.1 413", 0), 0u) << expect.substr(0, 300);
    EXPECT_NE(expect.find("Content-Length: "), std::string::npos);
}

TEST(HttpApiLimits, ChunkedBodyOverTheLimitIs413) {
    ServerOptions o = test_options();
    o.limits.max_body_bytes = 1 << 20;
    TestServer server(o);
    const std::string chunk(64 * 1024, ' ');
    std::size_t sent = 0;
    auto res = server.client().Post(
        "/v1/render",
        [&](std::size_t, httplib::DataSink& sink) {
            if (sent >= (2u << 20)) {
                sink.done();
                return true;
            }
            sent += chunk.size();
            return sink.write(chunk.data(), chunk.size());
        },
        "application/json");
    // The server may close before the client has sent everything; if an answer came, it is 413.
    if (res) {
        EXPECT_EQ(res->status, 413);
        EXPECT_EQ(error_of(res)["code"], "body_too_large");
    }
    auto health = server.client().Get("/healthz");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
}

TEST(HttpApiLimits, RenderTimeIsLimited) {
    ServerOptions o = test_options();
    o.render_timeout_s = 1;
    TestServer server(o);
    auto res = server.client().Post("/v1/render", long_scene(), "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 413);
    const json e = error_of(res);
    EXPECT_EQ(e["code"], "render_timeout");
    EXPECT_NE(e["message"].get<std::string>().find("--render-timeout-s 1"), std::string::npos);
}

TEST(HttpApiLimits, FullQueueIs503WithRetryAfter) {
    ServerOptions o = test_options();
    o.max_concurrent = 1;
    o.max_queue = 1;
    TestServer server(o);
    const std::string running = submit_job(server, long_scene());
    const std::string waiting = submit_job(server, long_scene());
    auto status = server.client().Get(("/v1/jobs/" + waiting).c_str());
    ASSERT_TRUE(status);
    EXPECT_EQ(json::parse(status->body)["state"], "queued");
    EXPECT_TRUE(eventually([&] { return metric(server, "tessera_render_queue_length") == 1; }));
    for (const char* route : {"/v1/render", "/v1/jobs"}) {
        auto res = server.client().Post(route, sphere_scene(8, 8), "application/json");
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 503) << route;
        EXPECT_EQ(res->get_header_value("Retry-After"), "1") << route;
        EXPECT_EQ(error_of(res)["code"], "busy");
    }
    // Other requests are still answered.
    auto health = server.client().Get("/healthz");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
    // A cancelled queued job gives its place back at once, while the first still runs.
    server.client().Delete(("/v1/jobs/" + waiting).c_str());
    const std::string next = submit_job(server, long_scene());
    EXPECT_FALSE(next.empty());
    server.client().Delete(("/v1/jobs/" + next).c_str());
    server.client().Delete(("/v1/jobs/" + running).c_str());
    // Room again.
    auto res = server.client().Post("/v1/render", sphere_scene(8, 8), "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
}

// ---- Robustness ----

TEST(HttpApi, NoInputGetsA500) {
    TestServer server;
    std::string deep(200, '[');
    const std::vector<std::pair<std::string, std::string>> bodies = {
        {"", "application/json"},
        {"", ""},
        {"null", "application/json"},
        {"[]", "application/json"},
        {"42", ""},
        {"\"text\"", ""},
        {"{", "application/json"},
        {"{\"objects\": []}}", "application/json"},
        {std::string("\xff\xfe\x00\x01", 4), ""},
        {"{\"objects\": [], \"\xff\": 1}", "application/json"},
        {"{\"objects\": [{\"type\": \"sphere\", \"center\": [0,0,0], \"radius\": 1e999}]}", ""},
        {"{\"image\": {\"width\": 99999999999}, \"objects\": []}", ""},
        {"{\"image\": {\"width\": -1}, \"objects\": []}", ""},
        {deep, "application/json"},
        {"s 1 2\n", "text/x-nff"},
        {"v\nfrom x\n", ""},
        {"{\"objects\": []}", "multipart/form-data; boundary=xyz"},
        {"{\"objects\": []}", "application/x-www-form-urlencoded"},
    };
    for (const auto& [body, type] : bodies) {
        for (const char* route : {"/v1/render", "/v1/jobs"}) {
            auto res = server.client().Post(route, body, type);
            ASSERT_TRUE(res) << route << " " << body.substr(0, 40);
            EXPECT_LT(res->status, 500) << route << " " << body.substr(0, 40) << ": " << res->body;
            // Either a refusal with the error body, or an accepted render.
            if (res->status >= 400) {
                EXPECT_TRUE(error_of(res).is_object()) << res->body;
            }
        }
    }
    // Requests cpp-httplib itself refuses get the error body too.
    for (const std::string& request :
         {std::string("GARBAGE\r\n\r\n"),
          std::string("GET / HTTP/1.1\r\nHost: t\r\n"
                      "Range: bytes=x\r\n\r\n"),
          std::string("POST /v1/render HTTP/1.1\r\nContent-Length: nope\r\n\r\n"),
          std::string("POST /v1/render HTTP/1.1\r\nContent-Length: 5\r\n"
                      "Content-Encoding: bogus\r\n\r\nhello"),
          "GET /" + std::string(10000, 'a') + " HTTP/1.1\r\n\r\n"}) {
        const std::string answer = raw_exchange(server.port(), request);
        ASSERT_GE(answer.size(), 12u) << request.substr(0, 60);
        EXPECT_NE(answer[9], '5') << request.substr(0, 60) << " -> " << answer.substr(0, 200);
        EXPECT_NE(answer.find("{\"error\":"), std::string::npos) << answer.substr(0, 300);
    }
}

// Bounds cpp-httplib does not keep by itself (server/bounded_server.h).
TEST(HttpApi, ARequestThatDoesNotArriveInTimeIs408) {
    ServerOptions o = test_options();
    o.request_timeout_s = 1;
    TestServer server(o);
    // Headers that never end, a body that never comes, and a request line that never ends
    // (where cpp-httplib gives no answer of its own): each is cut off at the limit.
    for (const std::string& partial :
         {std::string("GET /healthz HTTP/1.1\r\nHost: t\r\nX-A: 1\r\n"),
          std::string("POST /v1/render HTTP/1.1\r\nHost: t\r\nContent-Length: 100\r\n\r\n{"),
          std::string("GET /healthz?aaaa")}) {
        const std::string answer = raw_exchange(server.port(), partial, std::chrono::seconds(20));
        EXPECT_EQ(answer.rfind("HTTP/1.1 408", 0), 0u) << partial << " -> " << answer;
        EXPECT_NE(answer.find("\"request_timeout\""), std::string::npos) << answer;
        EXPECT_NE(answer.find("--request-timeout-s 1"), std::string::npos) << answer;
        EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
    }
}

TEST(HttpApi, HeadersWithoutEndAre431) {
    TestServer server;
    std::string request = "GET /healthz HTTP/1.1\r\nHost: t\r\n";
    while (request.size() < (100 << 10))
        request += "X-Pad: " + std::string(1000, 'a') + "\r\n";
    for (const std::string& sent :
         {request + "\r\n", "GET /" + std::string(100 << 10, 'a') + " HTTP/1.1\r\n\r\n"}) {
        const std::string answer = raw_exchange(server.port(), sent);
        EXPECT_EQ(answer.rfind("HTTP/1.1 431", 0), 0u) << answer.substr(0, 300);
        EXPECT_NE(answer.find("\"headers_too_large\""), std::string::npos) << answer;
    }
    // The server goes on answering.
    auto res = server.client().Get("/healthz");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
}

// Two framings of one body are how a request is smuggled past a proxy that reads the other.
TEST(HttpApi, TwoLengthsOrALengthAndChunkedAre400) {
    TestServer server;
    for (const std::string& framing :
         {std::string("Content-Length: 15\r\nContent-Length: 3\r\n"),
          std::string("Content-Length: 15\r\nContent-Length: 15\r\n"),
          std::string("Content-Length: 3\r\nTransfer-Encoding: chunked\r\n")}) {
        const std::string answer =
            raw_exchange(server.port(), "POST /v1/render HTTP/1.1\r\nHost: t\r\n" + framing +
                                            "\r\n{\"objects\": []}");
        EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << framing << answer.substr(0, 300);
        EXPECT_NE(answer.find("\"bad_request\""), std::string::npos) << answer;
    }
}

TEST(HttpApi, RepeatedParametersAndUndecodedCodingsAreRefused) {
    TestServer server;
    const std::string scene = sphere_scene(4, 4);
    for (const char* query : {"?format=png&format=png", "?region=0,0,1,1&region=0,0,1,1", "?&"}) {
        auto res = server.client().Post((std::string("/v1/render") + query).c_str(), scene,
                                        "application/json");
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 400) << query;
    }
    auto res = server.client().Post("/v1/render", {{"Content-Encoding", "compress"}}, scene,
                                    "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 415);
    EXPECT_EQ(error_of(res)["code"], "unsupported_encoding");
}

// ---- A client that goes away ----

TEST(HttpApi, ARenderStopsWhenItsClientDisconnects) {
    TestServer server;
    const std::string scene = long_scene();
    const int fd = [&] {
        // A raw connection that sends the request and never reads the answer.
        const std::string request =
            "POST /v1/render HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
            "Content-Length: " +
            std::to_string(scene.size()) + "\r\n\r\n" + scene;
        int s = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<std::uint16_t>(server.port()));
        ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
        EXPECT_EQ(::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        ::send(s, request.data(), request.size(), MSG_NOSIGNAL);
        return s;
    }();
    ASSERT_TRUE(eventually([&] { return metric(server, "tessera_renders_in_flight") == 1; }));
    const auto closed = std::chrono::steady_clock::now();
    ::close(fd);
    // The render would take minutes; it ends once the server sees the connection gone.
    ASSERT_TRUE(eventually([&] { return metric(server, "tessera_renders_in_flight") == 0; }));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - closed)
            .count();
    std::printf("render stopped %.0f ms after its client closed the connection\n", ms);
    EXPECT_EQ(metric(server, "tessera_renders_total{outcome=\"cancelled\"}"), 1);
    // The access log says so, with nginx's 499.
    ASSERT_TRUE(eventually([&] {
        for (const std::string& line : server.log_lines())
            if (line.find("POST /v1/render 499 ") != std::string::npos) return true;
        return false;
    }));
}

// ---- Access log ----

TEST(HttpApi, OneAccessLogLinePerRequest) {
    TestServer server;
    auto c = server.client();
    const auto health = c.Get("/healthz");
    ASSERT_TRUE(health);
    c.Get("/nope");
    c.Post("/v1/render?format=pfm", sphere_scene(4, 4), "application/json");
    ASSERT_TRUE(eventually([&] { return server.log_lines().size() == 3; }));
    const auto lines = server.log_lines();
    const std::string healthz =
        " 127.0.0.1 GET /healthz 200 " + std::to_string(health->body.size()) + "B ";
    EXPECT_NE(lines[0].find(healthz), std::string::npos) << lines[0];
    EXPECT_NE(lines[1].find(" GET /nope 404 "), std::string::npos) << lines[1];
    EXPECT_NE(lines[2].find(" POST /v1/render?format=pfm 200 "), std::string::npos) << lines[2];
    for (const std::string& line : lines) {
        EXPECT_EQ(line.back(), '\n');
        EXPECT_NE(line.find("ms\n"), std::string::npos) << line;
    }
}

}  // namespace
}  // namespace tessera::server::test
