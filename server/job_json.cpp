#include "job_json.h"

#include "warnings_answer.h"

namespace tessera::server {

nlohmann::json status_json(const JobStatus& s, std::string_view id) {
    nlohmann::json j;
    if (!id.empty()) {
        const std::string base = "/v1/jobs/" + std::string(id);
        j["id"] = id;
        j["status"] = base;
        j["image"] = base + "/image";
        j["events"] = base + "/events";
    }
    j["state"] = state_name(s.state);
    j["progress"] = s.tiles_total > 0 ? static_cast<double>(s.tiles_done) / s.tiles_total : 1.0;
    j["tiles_done"] = s.tiles_done;
    j["tiles_total"] = s.tiles_total;
    j["elapsed_ms"] = static_cast<std::int64_t>(s.elapsed_ms);
    j["width"] = s.region.width;
    j["height"] = s.region.height;
    j["format"] = s.format == ImageFormat::pfm ? "pfm" : "png";
    if (s.stats) {
        j["render_ms"] = s.stats->ms;
        j["rays"] = s.stats->rays();
        j["samples"] = s.stats->samples;
    }
    if (s.error) j["error"] = error_object(*s.error);
    add_warnings(j, s.warnings ? *s.warnings : std::vector<SceneWarning>{});
    return j;
}

std::string_view image_media_type(ImageFormat format) {
    return format == ImageFormat::pfm ? "image/x-portable-floatmap" : "image/png";
}

std::string json_text(const nlohmann::json& value) {
    return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tessera::server
