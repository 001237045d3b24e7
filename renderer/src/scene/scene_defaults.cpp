#include "tessera/scene_defaults.h"

#include <nlohmann/json.hpp>

#include "tessera/scene.h"

namespace tessera {
namespace {

// ordered_json: the keys in the order of the format, which the page inserts new keys by. The
// key names are those of scene_json.cpp; a test reads this text back through parse_scene.
using Json = nlohmann::ordered_json;

Json vec3(const Vec3& v) {
    return Json::array({v.x, v.y, v.z});
}

const char* sampler_name(SamplerKind s) {
    switch (s) {
        case SamplerKind::random:
            return "random";
        case SamplerKind::stratified:
            return "stratified";
        case SamplerKind::sobol:
            return "sobol";
    }
    return "";
}

const char* transfer_name(Transfer t) {
    return t == Transfer::srgb ? "srgb" : "linear";
}

Json image(const ImageSpec& i) {
    return {{"width", i.width}, {"height", i.height}};
}

Json camera(const CameraSpec& c) {
    return {{"position", vec3(c.position)},
            {"look_at", vec3(c.look_at)},
            {"up", vec3(c.up)},
            {"fov", c.fov}};
}

Json adaptive(const AdaptiveSpec& a) {
    return {{"threshold", a.threshold}, {"max_samples", a.max_samples}};
}

Json render(const RenderSettings& r) {
    return {{"max_depth", r.max_depth},
            {"samples", r.samples},
            {"sampler", sampler_name(r.sampler)},
            {"adaptive", adaptive(r.adaptive.value_or(AdaptiveSpec{}))},
            {"seed", r.seed},
            {"background", vec3(r.background)},
            {"min_weight", r.min_weight},
            {"transfer", transfer_name(r.transfer)}};
}

Json pattern(const CheckerPattern& p) {
    return {{"type", "checker"}, {"color", vec3(p.color)}, {"size", p.size}};
}

Json material(const Material& m) {
    return {{"color", vec3(m.color)},
            {"diffuse", m.diffuse},
            {"specular", m.specular},
            {"shininess", m.shininess},
            {"reflectivity", m.reflectivity},
            {"transparency", m.transparency},
            {"ior", m.ior},
            {"pattern", pattern(m.pattern.value_or(CheckerPattern{}))}};
}

}  // namespace

std::string scene_defaults_json() {
    const Scene scene;
    Json s = {{"image", image(scene.image)},    {"camera", camera(scene.camera)},
              {"render", render(scene.render)}, {"ambient", vec3(scene.ambient)},
              {"materials", Json::object()},    {"lights", Json::array()}};
    const PointLight point;
    const RectLight rect;
    const Plane plane;
    const MeshTransform transform;
    Json all = {
        {"scene", std::move(s)},
        {"material", material(Material{})},
        {"lights",
         {{"point",
           {{"type", "point"}, {"color", vec3(point.color)}, {"intensity", point.intensity}}},
          {"rect",
           {{"type", "rect"},
            {"color", vec3(rect.color)},
            {"intensity", rect.intensity},
            {"samples", rect.samples}}}}},
        {"objects",
         {{"plane",
           {{"type", "plane"}, {"point", vec3(plane.point)}, {"normal", vec3(plane.normal)}}},
          {"mesh",
           {{"type", "mesh"},
            {"transform",
             {{"scale", vec3(transform.scale)},
              {"rotate", vec3(transform.rotate)},
              {"translate", vec3(transform.translate)}}}}}}},
        {"off_when_absent", {"/scene/render/adaptive", "/material/pattern"}}};
    return all.dump();
}

}  // namespace tessera
