// GET /v1/scene-defaults: the library's defaults of the scene format, which the web page shows
// for every key a scene leaves out. Read back through parse_scene, they are exactly what a
// default-constructed Scene holds: the names are the reader's and the values the model's.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tessera/scene.h"
#include "tessera/scene_defaults.h"
#include "tessera/scene_json.h"
#include "test_server.h"

namespace tessera::server::test {
namespace {

using nlohmann::ordered_json;

const ordered_json& defaults() {
    static const ordered_json d = ordered_json::parse(scene_defaults_json());
    return d;
}

// The defaults' scene part as a scene of its own (with one object, which a scene needs).
Scene parse_defaults_scene(bool with_adaptive) {
    ordered_json scene = defaults()["scene"];
    if (!with_adaptive) scene["render"].erase("adaptive");
    scene["objects"] =
        ordered_json::array({{{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}}});
    auto parsed = parse_scene(scene.dump());
    EXPECT_TRUE(parsed) << (parsed ? "" : parsed.error().message);
    return parsed ? *parsed : Scene{};
}

TEST(SceneDefaults, RouteAnswersTheLibrarysDefaultsWithAnETag) {
    TestServer server;
    auto res = server.client().Get("/v1/scene-defaults");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-cache");
    EXPECT_EQ(res->body, scene_defaults_json());
    const std::string etag = res->get_header_value("ETag");
    ASSERT_FALSE(etag.empty());

    // The page's copy is current: 304, no body.
    res = server.client().Get("/v1/scene-defaults", {{"If-None-Match", etag}});
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 304);
    EXPECT_TRUE(res->body.empty());
    res = server.client().Head("/v1/scene-defaults");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    res = server.client().Post("/v1/scene-defaults", "{}", "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 405);
}

TEST(SceneDefaults, MatchADefaultConstructedScene) {
    const Scene d;
    const ordered_json& s = defaults()["scene"];
    EXPECT_EQ(s["image"]["width"], d.image.width);
    EXPECT_EQ(s["image"]["height"], d.image.height);
    EXPECT_EQ(s["camera"]["fov"], d.camera.fov);
    EXPECT_EQ(s["render"]["samples"], d.render.samples);
    EXPECT_EQ(s["render"]["max_depth"], d.render.max_depth);
    EXPECT_EQ(s["render"]["sampler"], "stratified");
    EXPECT_EQ(s["render"]["adaptive"]["threshold"], AdaptiveSpec{}.threshold);
    EXPECT_EQ(s["render"]["adaptive"]["max_samples"], AdaptiveSpec{}.max_samples);
    EXPECT_EQ(defaults()["material"]["shininess"], Material{}.shininess);
    EXPECT_EQ(defaults()["lights"]["rect"]["samples"], RectLight{}.samples);
    EXPECT_EQ(defaults()["off_when_absent"],
              ordered_json::array({"/scene/render/adaptive", "/material/pattern"}));
}

// Every key is one the reader takes (it refuses unknown keys), and each value reads back to the
// model's default: nothing in the defaults is spelt differently from the format.
TEST(SceneDefaults, ReadBackThroughTheReaderAsTheModelsDefaults) {
    const Scene d;
    const Scene s = parse_defaults_scene(false);
    EXPECT_EQ(s.image.width, d.image.width);
    EXPECT_EQ(s.image.height, d.image.height);
    EXPECT_EQ(s.camera.position, d.camera.position);
    EXPECT_EQ(s.camera.look_at, d.camera.look_at);
    EXPECT_EQ(s.camera.up, d.camera.up);
    EXPECT_EQ(s.camera.fov, d.camera.fov);
    EXPECT_EQ(s.render.max_depth, d.render.max_depth);
    EXPECT_EQ(s.render.samples, d.render.samples);
    EXPECT_EQ(s.render.sampler, d.render.sampler);
    EXPECT_FALSE(s.render.adaptive);
    EXPECT_EQ(s.render.seed, d.render.seed);
    EXPECT_EQ(s.render.background, d.render.background);
    EXPECT_EQ(s.render.min_weight, d.render.min_weight);
    EXPECT_EQ(s.render.transfer, d.render.transfer);
    EXPECT_EQ(s.ambient, d.ambient);

    const Scene a = parse_defaults_scene(true);
    ASSERT_TRUE(a.render.adaptive);
    EXPECT_EQ(a.render.adaptive->threshold, AdaptiveSpec{}.threshold);
    EXPECT_EQ(a.render.adaptive->max_samples, AdaptiveSpec{}.max_samples);
}

TEST(SceneDefaults, MaterialLightsAndObjectsReadBackAsTheModelsDefaults) {
    ordered_json scene = {{"materials", {{"m", defaults()["material"]}}},
                          {"lights", ordered_json::array()}};
    ordered_json point = defaults()["lights"]["point"];
    point["position"] = {0, 1, 0};
    ordered_json rect = defaults()["lights"]["rect"];
    rect["corner"] = {0, 1, 0};
    rect["edge_u"] = {1, 0, 0};
    rect["edge_v"] = {0, 0, 1};
    scene["lights"] = {point, rect};
    ordered_json mesh = defaults()["objects"]["mesh"];
    mesh["positions"] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh["triangles"] = {{0, 1, 2}};
    mesh["material"] = "m";
    scene["objects"] = {defaults()["objects"]["plane"], mesh};
    auto parsed = parse_scene(scene.dump());
    ASSERT_TRUE(parsed) << parsed.error().message;

    const Material dm;
    const Material& m = parsed->materials.at("m");
    EXPECT_EQ(m.color, dm.color);
    EXPECT_EQ(m.diffuse, dm.diffuse);
    EXPECT_EQ(m.specular, dm.specular);
    EXPECT_EQ(m.shininess, dm.shininess);
    EXPECT_EQ(m.reflectivity, dm.reflectivity);
    EXPECT_EQ(m.transparency, dm.transparency);
    EXPECT_EQ(m.ior, dm.ior);
    ASSERT_TRUE(m.pattern);
    EXPECT_EQ(m.pattern->color, CheckerPattern{}.color);
    EXPECT_EQ(m.pattern->size, CheckerPattern{}.size);

    const auto& p = std::get<PointLight>(parsed->lights.at(0));
    EXPECT_EQ(p.color, PointLight{}.color);
    EXPECT_EQ(p.intensity, PointLight{}.intensity);
    const auto& r = std::get<RectLight>(parsed->lights.at(1));
    EXPECT_EQ(r.color, RectLight{}.color);
    EXPECT_EQ(r.intensity, RectLight{}.intensity);
    EXPECT_EQ(r.samples, RectLight{}.samples);
    EXPECT_FALSE(r.adaptive);

    const auto& plane = std::get<Plane>(parsed->objects.at(0));
    EXPECT_EQ(plane.point, Plane{}.point);
    EXPECT_EQ(plane.normal, Plane{}.normal);
    const auto& t = std::get<Mesh>(parsed->objects.at(1)).transform;
    EXPECT_EQ(t.scale, MeshTransform{}.scale);
    EXPECT_EQ(t.rotate, MeshTransform{}.rotate);
    EXPECT_EQ(t.translate, MeshTransform{}.translate);
}

}  // namespace
}  // namespace tessera::server::test
