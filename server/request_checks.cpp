#include "request_checks.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <variant>
#include <vector>

#include "ascii_lower.h"
#include "multipart_body.h"
#include "scene_cache.h"
#include "tessera/nff.h"
#include "tessera/scene_json.h"
#include "tessera/work_estimate.h"

namespace tessera::server {

namespace {

// The media type of a Content-Type value, lower case, without parameters ("; charset=...").
std::string media_type(std::string_view content_type) {
    std::string_view type = content_type.substr(0, content_type.find(';'));
    while (!type.empty() && std::isspace(static_cast<unsigned char>(type.front())))
        type.remove_prefix(1);
    while (!type.empty() && std::isspace(static_cast<unsigned char>(type.back())))
        type.remove_suffix(1);
    return ascii_lower(type);
}

// A region= value, refused with the text and the reason.
Expected<Region, ApiError> parse_region_param(std::string_view text) {
    auto region = parse_region(text);
    if (!region)
        return Unexpected{bad_request("region=" + std::string(text) + ": " + region.error())};
    return *region;
}

std::string with_flag(std::int64_t limit, std::string_view flag) {
    return std::to_string(limit) + " (" + std::string(flag) + ")";
}

}  // namespace

Expected<RenderQuery, ApiError> parse_render_query(const QueryParams& params) {
    RenderQuery query;
    for (auto it = params.begin(); it != params.end(); it = params.upper_bound(it->first)) {
        const std::string& key = it->first;
        if (params.count(key) > 1) return Unexpected{bad_request(key + " given twice")};
        const std::string& value = it->second;
        if (key == "format") {
            if (value == "png") {
                query.format = ImageFormat::png;
            } else if (value == "pfm") {
                query.format = ImageFormat::pfm;
            } else {
                return Unexpected{bad_request("format=" + value + ": must be png or pfm")};
            }
        } else if (key == "scene") {
            if (!is_scene_id(value)) return Unexpected{bad_scene_id(value)};
            query.scene = value;
        } else if (key == "region") {
            auto region = parse_region_param(value);
            if (!region) return Unexpected{region.error()};
            query.region = *region;
            query.region_text = value;
        } else {
            return Unexpected{bad_request("unknown query parameter '" + key +
                                          "' (known: format, region, scene)")};
        }
    }
    return query;
}

std::optional<ApiError> check_query_text(std::string_view target) {
    const std::size_t mark = target.find('?');
    if (mark == std::string_view::npos) return std::nullopt;
    std::string_view query = target.substr(mark + 1);
    std::vector<std::string_view> keys;
    while (true) {
        const std::size_t amp = std::min(query.find('&'), query.size());
        const std::string_view part = query.substr(0, amp);
        const std::string_view key = part.substr(0, part.find('='));
        if (key.empty()) {
            return bad_request("the query has an empty parameter ('" + std::string(part) +
                               "'): remove the stray '&' or '='");
        }
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
            return bad_request(std::string(key) + " given twice");
        }
        keys.push_back(key);
        if (amp == query.size()) break;
        query.remove_prefix(amp + 1);
    }
    return std::nullopt;
}

std::optional<ApiError> check_codings(std::string_view content_encoding,
                                      std::string_view transfer_encoding) {
    if (!content_encoding.empty() && content_encoding != "identity" && content_encoding != "gzip" &&
        content_encoding != "deflate" && content_encoding != "br") {
        ApiError e = library_status(415);
        e.message = "Content-Encoding: " + std::string(content_encoding) +
                    ": not supported (gzip, deflate, br or none)";
        return e;
    }
    std::string transfer(transfer_encoding);
    std::transform(transfer.begin(), transfer.end(), transfer.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (!transfer.empty() && transfer != "chunked") {
        return bad_request("Transfer-Encoding: " + std::string(transfer_encoding) +
                           ": only chunked is taken");
    }
    return std::nullopt;
}

std::optional<ApiError> check_content_length(std::string_view content_length,
                                             std::uint64_t max_body_bytes) {
    if (content_length.empty()) return std::nullopt;
    std::uint64_t size = 0;
    const auto [end, ec] =
        std::from_chars(content_length.data(), content_length.data() + content_length.size(), size);
    if (ec == std::errc::result_out_of_range) return body_too_large(0, max_body_bytes);
    if (ec != std::errc() || end != content_length.data() + content_length.size()) {
        return bad_request("Content-Length: " + std::string(content_length) +
                           ": not a number of bytes");
    }
    if (size > max_body_bytes) return body_too_large(size, max_body_bytes);
    return std::nullopt;
}

Expected<ValidScene, ApiError> parse_scene_body(std::string_view body,
                                                std::string_view content_type, int threads,
                                                const std::map<std::string, std::string>& files) {
    const std::string type = media_type(content_type);
    PartFiles parts(files);
    const SceneFiles read = parts.files();
    Expected<ValidScene, SceneError> parsed =
        type == "text/x-nff" || type == "application/x-nff" ? parse_valid_nff(body)
        : type == "application/json"                        ? parse_valid_scene(body, threads, read)
                                     : parse_valid_scene_text(body, "", threads, read);
    if (!parsed) return Unexpected{scene_refused(parsed.error())};
    const std::vector<std::string> unreferenced = parts.unreferenced();
    if (unreferenced.empty()) return std::move(parsed).value();
    // Rare (a client sends what its scene names): the scene is validated again with them.
    Scene scene = std::move(parsed).value().release();
    for (const std::string& name : unreferenced)
        scene.warnings.push_back({"", unreferenced_part_warning(name)});
    auto warned = validated(std::move(scene));
    if (!warned) return Unexpected{scene_refused(warned.error())};
    return std::move(warned).value();
}

namespace {

std::int64_t pixels_of(const RenderQuery& query, const ImageSpec& image) {
    return query.region ? query.region->pixel_count()
                        : static_cast<std::int64_t>(image.width) * image.height;
}

std::optional<ApiError> check_pixels(const RenderQuery& query, const ImageSpec& image,
                                     const Limits& limits) {
    const std::int64_t pixels = pixels_of(query, image);
    if (pixels <= limits.max_pixels) return std::nullopt;
    const std::string what = query.region ? "region of " : "image of ";
    return over_limit(what + std::to_string(pixels) + " pixels is over the limit of " +
                          with_flag(limits.max_pixels, "--max-pixels"),
                      query.region ? "" : "/image");
}

// Last, the whole: pixels x samples x the largest ray tree that max_depth, min_weight and
// the materials allow (a tree of reflection plus transmission doubles at every level).
std::optional<ApiError> check_rays(const SceneCost& cost, const RenderQuery& query,
                                   const Limits& limits) {
    const double rays = static_cast<double>(pixels_of(query, cost.image)) * cost.rays_per_pixel;
    if (rays <= limits.max_rays) return std::nullopt;
    char text[160];
    std::snprintf(text, sizeof text,
                  "the render may trace up to %.3g rays at worst (pixels x samples x ray "
                  "tree to max_depth), over the limit of %.3g (--max-rays)",
                  rays, limits.max_rays);
    return over_limit(text);
}

}  // namespace

SceneCost scene_cost(const Scene& scene) {
    return SceneCost{scene.image, worst_case_rays(scene, 1)};
}

std::optional<ApiError> check_scene_limits(const Scene& scene, const Limits& limits) {
    const RenderSettings& render = scene.render;
    const std::string samples_limit = with_flag(limits.max_samples, "--max-samples");
    if (render.samples > limits.max_samples) {
        return over_limit("/render/samples: " + std::to_string(render.samples) +
                              " samples per pixel is over the limit of " + samples_limit,
                          "/render/samples");
    }
    if (render.adaptive && render.adaptive->max_samples > limits.max_samples) {
        return over_limit(
            "/render/adaptive/max_samples: " + std::to_string(render.adaptive->max_samples) +
                " samples per pixel is over the limit of " + samples_limit,
            "/render/adaptive/max_samples");
    }
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const auto* rect = std::get_if<RectLight>(&scene.lights[i]);
        if (rect && rect->samples > limits.max_samples) {
            const std::string path = "/lights/" + std::to_string(i) + "/samples";
            return over_limit(path + ": " + std::to_string(rect->samples) +
                                  " shadow rays per point is over the limit of " + samples_limit,
                              path);
        }
    }
    if (render.max_depth > limits.max_depth) {
        return over_limit("/render/max_depth: " + std::to_string(render.max_depth) +
                              " is over the limit of " + with_flag(limits.max_depth, "--max-depth"),
                          "/render/max_depth");
    }
    const std::uint64_t triangles = triangle_count(scene);
    if (triangles > limits.max_triangles) {
        return over_limit(
            "/objects: " + std::to_string(triangles) + " triangles is over the limit of " +
                with_flag(static_cast<std::int64_t>(limits.max_triangles), "--max-triangles"),
            "/objects");
    }
    return std::nullopt;
}

std::optional<ApiError> check_region_limits(const SceneCost& cost, const RenderQuery& query,
                                            const Limits& limits) {
    if (auto refused = check_pixels(query, cost.image, limits)) return refused;
    return check_rays(cost, query, limits);
}

std::optional<ApiError> check_limits(const Scene& scene, const RenderQuery& query,
                                     const Limits& limits) {
    if (auto refused = check_pixels(query, scene.image, limits)) return refused;
    if (auto refused = check_scene_limits(scene, limits)) return refused;
    // The ray bound is weighed only for a depth within its limit (it grows as 2^max_depth).
    return check_rays(scene_cost(scene), query, limits);
}

std::optional<ApiError> check_region(const RenderQuery& query, const ImageSpec& image) {
    if (!query.region) return std::nullopt;
    if (query.region->fits_inside(image.width, image.height)) return std::nullopt;
    return bad_request("region=" + query.region_text + ": outside the " +
                       std::to_string(image.width) + "x" + std::to_string(image.height) + " image");
}

Expected<RenderRequest, ApiError> check_render_request(
    RenderQuery query, std::string_view body, std::string_view content_type, const Limits& limits,
    int threads, const std::map<std::string, std::string>& files) {
    auto scene = parse_scene_body(body, content_type, threads, files);
    if (!scene) return Unexpected{scene.error()};
    const ImageSpec& image = scene->scene().image;
    if (auto refused = check_region(query, image)) return Unexpected{*refused};
    if (auto refused = check_limits(scene->scene(), query, limits)) return Unexpected{*refused};
    const Region region = query.region.value_or(Region{0, 0, image.width, image.height});
    RenderRequest request;
    request.warnings = scene->scene().warnings;
    request.scene = std::move(scene).value();
    request.query = std::move(query);
    request.region = region;
    return request;
}

Expected<RenderRequest, ApiError> check_kept_render_request(RenderQuery query,
                                                            std::shared_ptr<const World> world,
                                                            const SceneCost& cost,
                                                            Transfer transfer, const Limits& limits,
                                                            std::vector<SceneWarning> warnings) {
    if (auto refused = check_region(query, cost.image)) return Unexpected{*refused};
    if (auto refused = check_region_limits(cost, query, limits)) return Unexpected{*refused};
    RenderRequest request;
    request.world = std::move(world);
    request.transfer = transfer;
    request.warnings = std::move(warnings);
    request.region = query.region.value_or(Region{0, 0, cost.image.width, cost.image.height});
    request.query = std::move(query);
    return request;
}

}  // namespace tessera::server
