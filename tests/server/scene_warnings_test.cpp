// A scene's warnings reach the client in every answer (docs/http-api.md "Warnings"): the
// X-Tessera-Warnings header of an image, the "warnings" array of a job's and a kept scene's
// JSON, a render by ?scene= id as much as one with the body, and the counter in /metrics.
// The header stays header-safe and bounded whatever the messages hold.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "multipart_body.h"
#include "tessera/client/scene_id.h"
#include "test_server.h"
#include "warnings_answer.h"

namespace tessera::server::test {
namespace {

using nlohmann::json;

// A pyramid whose side faces name a normal of zero length (line 7): the read goes on, each
// such triangle shading with its face's normal, and says so.
const std::string kBadNormalObj =
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\n"
    "vn 0 1 0\nvn 0 0 0\n"
    "f 1//1 2//1 3//1 4//1\nf 1//2 5//2 2//2\nf 2//2 5//2 3//2\nf 3//1 5//1 4//1\n";

std::string scene_with(const json& mesh) {
    json scene = {
        {"image", {{"width", 16}, {"height", 12}}},
        {"camera", {{"position", {2, 2, 4}}, {"look_at", {0, 0.5, 0}}}},
        {"lights", {{{"type", "point"}, {"position", {-3, 5, 3}}}}},
        {"objects", {{{"type", "sphere"}, {"center", {0, -100, 0}}, {"radius", 99}}, mesh}}};
    return scene.dump();
}

const std::string kWarned = scene_with({{"type", "mesh"}, {"obj", kBadNormalObj}});

// The warning the bad normal gives, as every answer must name it.
void expect_bad_normal(const json& warnings) {
    ASSERT_TRUE(warnings.is_array()) << warnings;
    ASSERT_EQ(warnings.size(), 1u) << warnings;
    EXPECT_EQ(warnings[0]["path"], "/objects/1");
    const std::string message = warnings[0]["message"];
    EXPECT_TRUE(message.starts_with("line 7: ")) << message;
    EXPECT_NE(message.find("zero length"), std::string::npos) << message;
}

void expect_bad_normal_header(const httplib::Result& res) {
    ASSERT_TRUE(res);
    const std::string header = res->get_header_value(std::string(kWarningsHeader));
    EXPECT_TRUE(header.starts_with("1 warning: /objects/1: line 7: ")) << header;
    EXPECT_NE(header.find("zero length"), std::string::npos) << header;
}

TEST(SceneWarnings, ARenderWhoseObjHasAZeroNormalIs200WithTheHeaderNamingIt) {
    TestServer server;
    const auto res = server.client().Post("/v1/render", kWarned, "application/json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    expect_bad_normal_header(res);
    EXPECT_EQ(metric(server, "tessera_scene_warnings_total"), 1);
    // A scene with nothing to say has no header.
    const auto clean =
        server.client().Post("/v1/render", test::sphere_scene(8, 8), "application/json");
    ASSERT_TRUE(clean);
    ASSERT_EQ(clean->status, 200) << clean->body;
    EXPECT_FALSE(clean->has_header(std::string(kWarningsHeader)));
    EXPECT_EQ(metric(server, "tessera_scene_warnings_total"), 1);
}

TEST(SceneWarnings, AJobsAnswersCarryTheArrayAndItsImageTheHeader) {
    TestServer server;
    const auto submitted = server.client().Post("/v1/jobs", kWarned, "application/json");
    ASSERT_TRUE(submitted);
    ASSERT_EQ(submitted->status, 202) << submitted->body;
    const json accepted = json::parse(submitted->body);
    expect_bad_normal(accepted["warnings"]);
    const json status = wait_job(server, accepted["id"]);
    EXPECT_EQ(status["state"], "done");
    expect_bad_normal(status["warnings"]);
    const std::vector<Event> events = read_events(server, accepted["id"]);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().name, "done");
    expect_bad_normal(events.back().data["warnings"]);
    const auto polled = server.client().Get("/v1/jobs/" + accepted["id"].get<std::string>());
    ASSERT_TRUE(polled);
    expect_bad_normal(json::parse(polled->body)["warnings"]);
    const auto image =
        server.client().Get("/v1/jobs/" + accepted["id"].get<std::string>() + "/image");
    ASSERT_TRUE(image);
    EXPECT_EQ(image->status, 200);
    expect_bad_normal_header(image);
    // A job without warnings says so with an empty array.
    const std::string clean = submit_job(server, test::sphere_scene(8, 8));
    EXPECT_EQ(wait_job(server, clean)["warnings"], json::array());
}

TEST(SceneWarnings, AKeptSceneKeepsItsWarningsForItsJsonAndEveryRenderById) {
    TestServer server;
    const std::string id = client::scene_id(kWarned);
    const auto put = server.client().Put("/v1/scenes/" + id, kWarned, "application/json");
    ASSERT_TRUE(put);
    ASSERT_EQ(put->status, 201) << put->body;
    expect_bad_normal(json::parse(put->body)["warnings"]);
    // Uploaded again (nothing built): the same warnings, counted once.
    const auto again = server.client().Post("/v1/scenes", kWarned, "application/json");
    ASSERT_TRUE(again);
    expect_bad_normal(json::parse(again->body)["warnings"]);
    const auto get = server.client().Get("/v1/scenes/" + id);
    ASSERT_TRUE(get);
    ASSERT_EQ(get->status, 200);
    expect_bad_normal(json::parse(get->body)["warnings"]);
    const auto by_id =
        server.client().Post("/v1/render?scene=" + id + "&region=0,0,8,8", "", "application/json");
    ASSERT_TRUE(by_id);
    ASSERT_EQ(by_id->status, 200) << by_id->body;
    expect_bad_normal_header(by_id);
    const auto job = server.client().Post("/v1/jobs?scene=" + id, "", "application/json");
    ASSERT_TRUE(job);
    ASSERT_EQ(job->status, 202) << job->body;
    expect_bad_normal(json::parse(job->body)["warnings"]);
    EXPECT_EQ(metric(server, "tessera_scene_warnings_total"), 1);
    // A scene without any: an empty array.
    const auto clean =
        server.client().Post("/v1/scenes", test::sphere_scene(8, 8), "application/json");
    ASSERT_TRUE(clean);
    EXPECT_EQ(json::parse(clean->body)["warnings"], json::array());
}

TEST(SceneWarnings, AMeshFilesWarningsAndAnUnnamedPartReachTheHeader) {
    TestServer server;
    const std::string scene = scene_with({{"type", "mesh"}, {"file", "models/bad.obj"}});
    const httplib::MultipartFormDataItems items{
        {"scene", scene, "scene.json", "application/json"},
        {"models/bad.obj", kBadNormalObj, "models/bad.obj", "application/octet-stream"},
        {"notes.txt", "hello", "notes.txt", "text/plain"}};
    const auto res = server.client().Post("/v1/render", items);
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    const std::string header = res->get_header_value(std::string(kWarningsHeader));
    EXPECT_TRUE(header.starts_with("2 warnings: /objects/1: models/bad.obj line 7: ")) << header;
    EXPECT_NE(header.find(" | part "), std::string::npos) << header;
    EXPECT_NE(header.find("notes.txt"), std::string::npos) << header;
}

std::vector<SceneWarning> many(std::size_t n, const std::string& message) {
    std::vector<SceneWarning> out;
    for (std::size_t i = 0; i < n; ++i)
        out.push_back({"/objects/" + std::to_string(i), message});
    return out;
}

TEST(SceneWarnings, TheHeaderIsPrintableAsciiWithEveryOddByteEscaped) {
    EXPECT_EQ(warnings_header({}), "");
    const std::string header = warnings_header(
        {{"/objects/0", "line 1:\r\nX-Injected: 1 caf\xc3\xa9 50% | ok"}, {"", "second; fine"}});
    EXPECT_EQ(header,
              "2 warnings: /objects/0: line 1:%0D%0AX-Injected: 1 caf%C3%A9 50%25 %7C ok | "
              "second; fine");
    for (const char c : header) {
        EXPECT_TRUE(c >= 0x20 && c <= 0x7e) << static_cast<int>(static_cast<unsigned char>(c));
    }
}

TEST(SceneWarnings, TheHeaderIsBoundedAndCountsWhatItLeavesOut) {
    const std::string header = warnings_header(many(500, "a warning of some forty bytes or so"));
    EXPECT_LE(header.size(), kMaxWarningsHeaderBytes);
    EXPECT_TRUE(header.starts_with("500 warnings: /objects/0: a warning")) << header;
    // Every one is either shown or counted.
    std::size_t shown = 1;
    for (std::size_t at = header.find(" | "); at != std::string::npos;
         at = header.find(" | ", at + 1))
        ++shown;
    const std::string more = " (and " + std::to_string(500 - shown) + " more)";
    EXPECT_TRUE(header.ends_with(more)) << header;
    // One message longer than the bound shows cut, never splitting an escape.
    const std::string huge = warnings_header(many(2, std::string(5000, '\n')));
    EXPECT_LE(huge.size(), kMaxWarningsHeaderBytes);
    EXPECT_TRUE(huge.ends_with("%0A... (and 1 more)")) << huge.substr(huge.size() - 40);
}

TEST(SceneWarnings, TheJsonListsTheFirstWithinItsBoundsAndCountsTheRest) {
    json answer;
    add_warnings(answer, many(kMaxWarningsListed + 7, "short"));
    ASSERT_EQ(answer["warnings"].size(), kMaxWarningsListed);
    EXPECT_EQ(answer["warnings_more"], 7);
    EXPECT_EQ(answer["warnings"][99]["path"], "/objects/99");
    // Long messages, cut, and fewer of them, within the bytes; control bytes count escaped.
    json cut;
    add_warnings(cut, many(50, std::string(3000, '\x01')));
    const std::size_t listed = cut["warnings"].size();
    EXPECT_GE(listed, 1u);
    EXPECT_LT(listed, 50u);
    EXPECT_EQ(cut["warnings_more"], 50 - listed);
    EXPECT_LE(cut.dump().size(), kMaxWarningsJsonBytes + 200);
    const std::string message = cut["warnings"][0]["message"];
    EXPECT_EQ(message.size(), kMaxWarningBytes);
    EXPECT_TRUE(message.ends_with("\x01...")) << message;
    json few;
    add_warnings(few, many(2, "m"));
    EXPECT_EQ(few["warnings"].size(), 2u);
    EXPECT_FALSE(few.contains("warnings_more"));
}

}  // namespace
}  // namespace tessera::server::test
