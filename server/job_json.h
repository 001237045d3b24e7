// The JSON form of a job's status, as GET /v1/jobs/ID answers it and the last event of its
// stream carries it: {"state", "progress", "tiles_done", "tiles_total", "elapsed_ms",
// "error"?, ..., "warnings"} (docs/http-api.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "jobs.h"

namespace tessera::server {

// `id` adds "id" and the job's links ("status", "image", "events"); empty leaves them out.
nlohmann::json status_json(const JobStatus& status, std::string_view id = {});

// The image's media type: image/png, or image/x-portable-floatmap for PFM.
std::string_view image_media_type(ImageFormat format);

// JSON text for an answer or an event; bytes of the request that are not UTF-8 (quoted in an
// error message) are replaced rather than failing the answer.
std::string json_text(const nlohmann::json& value);

}  // namespace tessera::server
