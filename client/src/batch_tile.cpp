#include "tessera/client/batch_tile.h"

#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace tessera::client {

Region batch_tile(int width, int height, int tiles, int index) {
    if (tiles < 1 || tiles > height || index < 0 || index >= tiles) {
        throw std::invalid_argument("batch_tile: needs 1 <= tiles <= height and index < tiles");
    }
    const int base = height / tiles, taller = height % tiles;
    const int y = index * base + std::min(index, taller);
    return {0, y, width, base + (index < taller ? 1 : 0)};
}

std::uint64_t scene_hash(std::string_view text) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const char c : text) {
        h ^= static_cast<unsigned char>(c);
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string to_json(const TileIdentity& t) {
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016" PRIx64, t.scene_hash);
    const nlohmann::json j = {
        {"tessera_tile", 1},
        {"scene_hash", hash},
        {"tiles", t.tiles},
        {"index", t.index},
        {"width", t.width},
        {"height", t.height},
        {"region", {t.region.x, t.region.y, t.region.width, t.region.height}},
        {"format", t.format == ImageFormat::png ? "png" : "pfm"},
    };
    return j.dump(2) + "\n";
}

Expected<TileIdentity, std::string> parse_tile_identity(std::string_view text) {
    try {
        const auto j = nlohmann::json::parse(text);
        if (!j.is_object() || j.value("tessera_tile", 0) != 1) {
            return Unexpected{std::string("not a Tessera tile description")};
        }
        TileIdentity t;
        const std::string hash = j.at("scene_hash").get<std::string>();
        t.scene_hash = std::stoull(hash, nullptr, 16);
        t.tiles = j.at("tiles").get<int>();
        t.index = j.at("index").get<int>();
        t.width = j.at("width").get<int>();
        t.height = j.at("height").get<int>();
        const auto& r = j.at("region");
        if (!r.is_array() || r.size() != 4) return Unexpected{std::string("region: 4 numbers")};
        t.region = {r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>()};
        const std::string format = j.at("format").get<std::string>();
        if (format != "png" && format != "pfm") return Unexpected{"format: " + format};
        t.format = format == "png" ? ImageFormat::png : ImageFormat::pfm;
        return t;
    } catch (const std::exception& e) {
        return Unexpected{std::string("unreadable tile description: ") + e.what()};
    }
}

}  // namespace tessera::client
