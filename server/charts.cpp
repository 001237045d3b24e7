#include "charts.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "data_dir.h"

#ifndef TESSERA_SOURCE_CHARTS_DIR
#define TESSERA_SOURCE_CHARTS_DIR ""
#endif

namespace tessera::server {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSpeedAccuracy = "speed-accuracy.json";

}  // namespace

Expected<Charts, std::string> load_charts(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        return Unexpected{dir + ": " + (ec ? ec.message() : std::string("not a directory"))};
    }
    Charts charts;
    const fs::path file = fs::path(dir) / kSpeedAccuracy;
    // The 404 names no path of this machine (the start-up log says which directory).
    const std::string where = std::string("the charts directory's ") + kSpeedAccuracy;
    if (!fs::exists(file, ec)) {
        charts.missing = "no benchmark data yet: " + where + " does not exist";
        return charts;
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in) {
        charts.missing = "no benchmark data yet: " + where + " cannot be read";
        return charts;
    }
    // ordered_json: the curves keep the order the bench wrote them in.
    const auto data =
        nlohmann::ordered_json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
    if (data.is_discarded() || !data.is_object()) {
        charts.missing = "no benchmark data yet: " + where + " is not a JSON object";
        return charts;
    }
    charts.speed_accuracy = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return charts;
}

std::string default_charts_dir() {
    return default_data_dir("charts", fs::path("docs") / "charts", TESSERA_SOURCE_CHARTS_DIR);
}

}  // namespace tessera::server
