// Scenes with their files as multipart/form-data (docs/http-api.md "Files"), through a real
// server and cpp-httplib's own multipart client: the same image as the model given inline,
// the refusals of a missing file, a bad part name and an over-limit body, the scene id over
// the scene and its files, and parts the scene does not name reported.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "multipart_body.h"
#include "request_checks.h"
#include "tessera/client/scene_id.h"
#include "test_server.h"

namespace tessera::server::test {
namespace {

using nlohmann::json;

// A small closed mesh, with a normal and a face of four corners.
const std::string kObj =
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\n"
    "f 1 2 3 4\nf 1 5 2\nf 2 5 3\nf 3 5 4\nf 4 5 1\n";

std::string scene_with(const json& mesh) {
    json scene = {{"image", {{"width", 24}, {"height", 16}}},
                  {"camera", {{"position", {2, 2, 4}}, {"look_at", {0, 0.5, 0}}}},
                  {"lights", {{{"type", "point"}, {"position", {-3, 5, 3}}}}},
                  {"objects", {mesh}}};
    return scene.dump();
}

const std::string kByFile = scene_with({{"type", "mesh"}, {"file", "models/pyramid.obj"}});
const std::string kInline = scene_with({{"type", "mesh"}, {"obj", kObj}});

httplib::MultipartFormDataItems parts(const std::string& scene, const FileParts& files) {
    httplib::MultipartFormDataItems items{{"scene", scene, "scene.json", "application/json"}};
    for (const auto& [name, bytes] : files)
        items.push_back({name, bytes, name, "application/octet-stream"});
    return items;
}

TEST(MultipartBody, ARenderWithTheFileAsAPartIsTheImageOfTheModelInline) {
    TestServer server;
    const auto inline_res = server.client().Post("/v1/render", kInline, "application/json");
    ASSERT_TRUE(inline_res);
    ASSERT_EQ(inline_res->status, 200) << inline_res->body;
    const auto res =
        server.client().Post("/v1/render", parts(kByFile, {{"models/pyramid.obj", kObj}}));
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(res->body, inline_res->body);  // byte for byte
    // And as a job.
    const auto job =
        server.client().Post("/v1/jobs", parts(kByFile, {{"models/pyramid.obj", kObj}}));
    ASSERT_TRUE(job);
    ASSERT_EQ(job->status, 202) << job->body;
    const std::string id = json::parse(job->body)["id"];
    EXPECT_EQ(wait_job(server, id)["state"], "done");
    const auto image = server.client().Get("/v1/jobs/" + id + "/image");
    ASSERT_TRUE(image);
    EXPECT_EQ(image->body, inline_res->body);
}

TEST(MultipartBody, AFileTheSceneNamesButTheRequestLacksIs422NamingItsPathAndPointer) {
    TestServer server;
    const auto res = server.client().Post("/v1/render", parts(kByFile, {{"other.obj", kObj}}));
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 422) << res->body;
    const json error = error_of(res);
    EXPECT_EQ(error["code"], "invalid_scene");
    EXPECT_NE(error["message"].get<std::string>().find("models/pyramid.obj"), std::string::npos)
        << error;
    EXPECT_TRUE(error["path"].get<std::string>().starts_with("/objects/0")) << error;
    // The server never reads a scene's path from its own disk, even one that exists there.
    const std::string etc = scene_with({{"type", "mesh"}, {"file", "etc/hostname"}});
    const auto none = server.client().Post("/v1/render", parts(etc, {}));
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 422) << none->body;
}

TEST(MultipartBody, APartNamedByNoRelativePathIsRefused400NamingThePart) {
    TestServer server;
    for (const std::string name :
         {"../pyramid.obj", "/models/pyramid.obj", "models/../p.obj", "./models/pyramid.obj",
          "models\\pyramid.obj", "models//pyramid.obj", "C:/models/pyramid.obj"}) {
        for (const char* route : {"/v1/render", "/v1/jobs", "/v1/scenes"}) {
            const auto res = server.client().Post(route, parts(kByFile, {{name, kObj}}));
            ASSERT_TRUE(res) << name;
            EXPECT_EQ(res->status, 400) << name << " " << route << ": " << res->body;
            EXPECT_EQ(error_of(res)["code"], "bad_part") << res->body;
            EXPECT_NE(error_of(res)["message"].get<std::string>().find(name), std::string::npos)
                << res->body;
        }
    }
    // No scene part; a part given twice.
    auto res = server.client().Post(
        "/v1/render", httplib::MultipartFormDataItems{{"models/pyramid.obj", kObj, "", ""}});
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    EXPECT_EQ(error_of(res)["code"], "bad_part");
    EXPECT_NE(res->body.find("scene"), std::string::npos);
    auto twice = parts(kByFile, {{"models/pyramid.obj", kObj}});
    twice.push_back(twice.back());
    res = server.client().Post("/v1/render", twice);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    EXPECT_NE(res->body.find("twice"), std::string::npos) << res->body;
}

TEST(MultipartBody, TheBodyLimitCountsEveryPartTogether) {
    ServerOptions options = test_options();
    options.limits.max_body_bytes = 4096;
    TestServer server(options);
    // Each part alone is under the limit; together they are over it.
    const std::string half(3000, '#');
    const auto items = parts(kByFile, {{"models/pyramid.obj", kObj + half}, {"b.txt", half}});
    const auto res = server.client().Post("/v1/render", items);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 413) << res->body;
    EXPECT_EQ(error_of(res)["code"], "body_too_large");
    // Sent chunked (no Content-Length to refuse it by), the parts are counted as they come.
    std::string body;
    const std::string boundary = "xyzzy";
    for (const auto& item : items) {
        body += "--" + boundary + "\r\nContent-Disposition: form-data; name=\"" + item.name +
                "\"\r\n\r\n" + item.content + "\r\n";
    }
    body += "--" + boundary + "--\r\n";
    const auto chunked = server.client().Post(
        "/v1/render",
        [&](std::size_t offset, httplib::DataSink& sink) {
            if (offset < body.size()) {
                sink.write(body.data() + offset, std::min<std::size_t>(1000, body.size() - offset));
            } else {
                sink.done();
            }
            return true;
        },
        "multipart/form-data; boundary=" + boundary);
    ASSERT_TRUE(chunked);
    EXPECT_EQ(chunked->status, 413) << chunked->body;
}

TEST(MultipartBody, AKeptScenesIdCoversItsFilesAndRendersByIdAsWithTheBody) {
    TestServer server;
    const FileParts files{{"models/pyramid.obj", kObj}};
    const std::string id = client::scene_id(kByFile, files);
    EXPECT_NE(id, client::scene_id(kByFile));
    // The id of the scene's text alone is not this upload's.
    const auto wrong = server.client().Put("/v1/scenes/" + client::scene_id(kByFile),
                                           httplib::Headers{}, parts(kByFile, files));
    ASSERT_TRUE(wrong);
    EXPECT_EQ(wrong->status, 422) << wrong->body;
    EXPECT_EQ(error_of(wrong)["code"], "scene_hash_mismatch");
    const auto put =
        server.client().Put("/v1/scenes/" + id, httplib::Headers{}, parts(kByFile, files));
    ASSERT_TRUE(put);
    ASSERT_EQ(put->status, 201) << put->body;
    EXPECT_EQ(json::parse(put->body)["id"], id);
    // POST /v1/scenes computes the same id.
    const auto post = server.client().Post("/v1/scenes", parts(kByFile, files));
    ASSERT_TRUE(post);
    EXPECT_EQ(json::parse(post->body)["id"], id) << post->body;
    // One byte of the file changed is another scene.
    const auto other =
        server.client().Post("/v1/scenes", parts(kByFile, {{"models/pyramid.obj", kObj + "\n"}}));
    ASSERT_TRUE(other);
    EXPECT_NE(json::parse(other->body)["id"], id) << other->body;
    const auto by_id = server.client().Post("/v1/render?scene=" + id, "", "application/json");
    const auto direct = server.client().Post("/v1/render", kInline, "application/json");
    ASSERT_TRUE(by_id && direct);
    ASSERT_EQ(by_id->status, 200) << by_id->body;
    EXPECT_EQ(by_id->body, direct->body);
}

TEST(MultipartBody, APartTheSceneDoesNotNameIsAWarningNotAnError) {
    const FileParts files{{"models/pyramid.obj", kObj}, {"notes.txt", "hello"}};
    const auto scene = parse_scene_body(kByFile, "application/json", 1, files);
    ASSERT_TRUE(scene) << scene.error().message;
    const auto& warnings = scene->scene().warnings;
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].message.find("notes.txt"), std::string::npos) << warnings[0].message;
    // Every part named: no warning.
    const auto named =
        parse_scene_body(kByFile, "application/json", 1, {{"models/pyramid.obj", kObj}});
    ASSERT_TRUE(named);
    EXPECT_TRUE(named->scene().warnings.empty());
    // Over HTTP the render goes on.
    TestServer server;
    const auto res = server.client().Post("/v1/render", parts(kByFile, files));
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200) << res->body;
}

TEST(MultipartBody, PartNamesArePathsInsideTheScenesFolder) {
    EXPECT_FALSE(bad_file_path("models/spider.obj"));
    EXPECT_FALSE(bad_file_path("a.obj"));
    EXPECT_FALSE(bad_file_path("..a/b..c.obj"));  // dots inside names are fine
    for (const char* bad : {"", "/a", "..", "a/..", "a/../b", ".", "./a", "a//b", "a/", "a\\b",
                            "C:/a", "c:a", "a\nb"}) {
        EXPECT_TRUE(bad_file_path(bad)) << bad;
    }
}

}  // namespace
}  // namespace tessera::server::test
