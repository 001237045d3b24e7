#include "examples.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "data_dir.h"
#include "tessera/scene_json.h"

#ifndef TESSERA_SOURCE_SCENES_DIR
#define TESSERA_SOURCE_SCENES_DIR ""
#endif

namespace tessera::server {

namespace fs = std::filesystem;

Expected<Examples, std::string> load_examples(const std::string& dir) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->path().extension() == ".json" && it->is_regular_file(ec)) {
            files.push_back(it->path());
        }
    }
    if (ec) return Unexpected{dir + ": " + ec.message()};
    std::sort(files.begin(), files.end());

    Examples examples;
    // ordered_json: each scene is served with its keys in the author's order.
    nlohmann::ordered_json all = nlohmann::ordered_json::object();
    for (const fs::path& file : files) {
        std::ifstream in(file, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        if (!in) {
            examples.skipped.push_back(file.string() + ": cannot be read");
            continue;
        }
        const auto scene = parse_scene(text.str());
        if (!scene) {
            examples.skipped.push_back(file.string() + ": " + scene.error().message);
            continue;
        }
        all[file.stem().string()] = nlohmann::ordered_json::parse(text.str());
        examples.names.push_back(file.stem().string());
    }
    examples.json = all.dump();
    return examples;
}

std::string default_examples_dir() {
    return default_data_dir("scenes", "scenes", TESSERA_SOURCE_SCENES_DIR);
}

}  // namespace tessera::server
