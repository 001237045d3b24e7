#include "scene_info.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace tessera::client {

std::optional<SceneInfo> parse_scene_info(std::string_view json) {
    try {
        const auto j = nlohmann::json::parse(json);
        SceneInfo info;
        info.id = j.at("id").get<std::string>();
        info.width = j.at("width").get<int>();
        info.height = j.at("height").get<int>();
        if (info.width <= 0 || info.height <= 0) return std::nullopt;
        info.triangles = j.value("triangles", std::uint64_t{0});
        info.bytes = j.value("bytes", std::uint64_t{0});
        info.build_ms = std::max(0.0, j.value("build_ms", 0.0));
        info.kept = j.value("kept", true);
        // Optional, and only numbers: a server may say more of the scene than these.
        if (const auto s = j.find("samples"); s != j.end() && s->is_number_integer()) {
            info.samples = std::max(1, s->get<int>());
        }
        if (const auto l = j.find("lights"); l != j.end() && l->is_number_integer()) {
            info.lights = std::max(1, l->get<int>());
        }
        // Warnings of a shape not understood are skipped, never a failure of the render.
        if (const auto w = j.find("warnings"); w != j.end() && w->is_array()) {
            for (const auto& item : *w) {
                if (!item.is_object()) continue;
                const auto path = item.find("path");
                const auto message = item.find("message");
                if (message == item.end() || !message->is_string()) continue;
                info.warnings.push_back(
                    {path != item.end() && path->is_string() ? path->get<std::string>() : "",
                     message->get<std::string>()});
            }
        }
        if (const auto m = j.find("warnings_more"); m != j.end() && m->is_number_unsigned()) {
            info.warnings_more = m->get<std::uint64_t>();
        }
        return info;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

}  // namespace tessera::client
