#include "fake_scene_server.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "tessera/client/scene_id.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client::test {
namespace {

void error(httplib::Response& res, int status, const std::string& code) {
    res.status = status;
    res.set_content(nlohmann::json{{"error", {{"code", code}, {"message", code}}}}.dump(),
                    "application/json");
}

}  // namespace

FakeSceneServer::FakeSceneServer(Options options) : options_(std::move(options)) {
    server_.set_post_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        res.set_header("X-Tessera-Version", options_.version);
        const bool tile = req.method == "POST";
        res.set_header("X-Tessera-Build",
                       tile && !options_.tile_build.empty() ? options_.tile_build : options_.build);
    });
    auto info = [this](const std::string& id, const std::string& text) {
        const auto scene = parse_scene(text);
        nlohmann::json j{{"id", id},
                         {"width", options_.width > 0 ? options_.width : scene->image.width},
                         {"height", scene->image.height},
                         {"triangles", 0},
                         {"build_ms", 1.5},
                         {"bytes", text.size()},
                         {"kept", options_.keep || options_.amnesiac}};
        if (!options_.warnings.empty()) {
            j["warnings"] = nlohmann::json::parse(options_.warnings);
            if (options_.warnings_more > 0) j["warnings_more"] = options_.warnings_more;
        }
        return j.dump();
    };
    server_.Get(R"(/v1/scenes/([0-9a-f]+))",
                [this, info](const httplib::Request& req, httplib::Response& res) {
                    ++gets;
                    std::lock_guard lock(mutex_);
                    const auto it = scenes_.find(req.matches[1]);
                    if (it == scenes_.end()) return error(res, 404, "scene_not_found");
                    res.set_content(info(it->first, it->second), "application/json");
                });
    server_.Put(R"(/v1/scenes/([0-9a-f]+))",
                [this, info](const httplib::Request& req, httplib::Response& res) {
                    ++puts;
                    const std::string id = req.matches[1];
                    if (scene_id(req.body) != id) return error(res, 422, "scene_hash_mismatch");
                    if (!parse_scene(req.body)) return error(res, 422, "invalid_scene");
                    std::lock_guard lock(mutex_);
                    if (options_.keep && !options_.amnesiac) scenes_[id] = req.body;
                    res.status = 201;
                    res.set_content(info(id, req.body), "application/json");
                });
    server_.Post("/v1/render",
                 [this](const httplib::Request& req, httplib::Response& res) { render(req, res); });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
}

FakeSceneServer::~FakeSceneServer() {
    server_.stop();
    thread_.join();
}

void FakeSceneServer::forget() {
    std::lock_guard lock(mutex_);
    scenes_.clear();
}

void FakeSceneServer::render(const httplib::Request& req, httplib::Response& res) {
    std::string text = req.body;
    if (req.has_param("scene")) {
        ++tiles_by_id;
        if (!req.body.empty()) return error(res, 400, "body_with_scene_id");
        std::lock_guard lock(mutex_);
        const auto it = scenes_.find(req.get_param_value("scene"));
        if (it == scenes_.end()) {
            ++not_found;
            return error(res, 404, "scene_not_found");
        }
        text = it->second;
        if (options_.forget_every > 0 && ++tiles_since_forget_ >= options_.forget_every) {
            tiles_since_forget_ = 0;
            ++forgets;
            scenes_.clear();  // after this tile: the next one finds it gone
        }
    } else {
        ++tiles_with_body;
    }
    const auto scene = parse_scene(text);
    if (!scene) return error(res, 422, "invalid_scene");
    Region r{};
    std::sscanf(req.get_param_value("region").c_str(), "%d,%d,%d,%d", &r.x, &r.y, &r.width,
                &r.height);
    const ImageFormat format =
        req.get_param_value("format") == "pfm" ? ImageFormat::pfm : ImageFormat::png;
    RenderOptions o;
    o.region = r;
    const auto bytes =
        encode(tessera::render(World(*scene), o).image, format, scene->render.transfer);
    res.set_content(std::string(bytes.begin(), bytes.end()),
                    format == ImageFormat::png ? "image/png" : "image/x-portable-floatmap");
}

}  // namespace tessera::client::test
