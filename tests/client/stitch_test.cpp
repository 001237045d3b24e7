// Batch tiles: the bands cover the image once; stitched tiles are the whole render's bytes;
// a missing, duplicated or foreign tile is refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tessera/client/batch_tile.h"
#include "tessera/client/stitch.h"
#include "tessera/image_io.h"
#include "tessera/render.h"
#include "tessera/scene_json.h"
#include "tessera/world.h"

namespace tessera::client {
namespace {

const char* kScene = R"({"image": {"width": 50, "height": 37}, "render": {"samples": 2},
  "lights": [{"type": "point", "position": [2, 4, -3]}],
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1.2},
              {"type": "plane", "point": [0, -1.2, 0]}]})";

TEST(BatchTile, BandsCoverTheImageOnce) {
    for (int tiles : {1, 2, 5, 37}) {
        int next = 0;
        for (int i = 0; i < tiles; ++i) {
            const Region r = batch_tile(50, 37, tiles, i);
            EXPECT_EQ(r.x, 0);
            EXPECT_EQ(r.width, 50);
            EXPECT_EQ(r.y, next);
            EXPECT_GE(r.height, 37 / tiles);
            EXPECT_LE(r.height, 37 / tiles + 1);
            next += r.height;
        }
        EXPECT_EQ(next, 37);
    }
    EXPECT_THROW(batch_tile(50, 37, 38, 0), std::invalid_argument);
}

TEST(BatchTile, DescriptionsRoundTrip) {
    const TileIdentity id{scene_hash(kScene), 5, 3, 50, 37, batch_tile(50, 37, 5, 3),
                          ImageFormat::pfm};
    const auto back = parse_tile_identity(to_json(id));
    ASSERT_TRUE(back.has_value()) << back.error();
    EXPECT_EQ(*back, id);
    EXPECT_FALSE(parse_tile_identity("{}").has_value());
    EXPECT_FALSE(parse_tile_identity("not json").has_value());
    EXPECT_NE(scene_hash(kScene), scene_hash(std::string(kScene) + " "));
}

class Stitch : public ::testing::TestWithParam<ImageFormat> {
  protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("tessera-stitch-" + std::to_string(::getpid()) + "-" +
                std::to_string(static_cast<int>(GetParam())));
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    // Renders tile `index` of `tiles` as tessera render --tiles does, into the directory.
    std::string write_tile(std::string_view text, int tiles, int index) {
        const Scene s = parse_scene(text).value();
        const Region r = batch_tile(s.image.width, s.image.height, tiles, index);
        RenderOptions o;
        o.region = r;
        const auto bytes = encode(render(World(s), o).image, GetParam(), s.render.transfer);
        const std::string path =
            (dir_ / ("t" + std::to_string(index) + "of" + std::to_string(tiles))).string();
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        std::ofstream(sidecar_path(path)) << to_json(
            {scene_hash(text), tiles, index, s.image.width, s.image.height, r, GetParam()});
        return path;
    }

    std::filesystem::path dir_;
};

TEST_P(Stitch, TilesGiveTheWholeRendersBytes) {
    const Scene s = parse_scene(kScene).value();
    const auto whole = encode(render(World(s)).image, GetParam(), s.render.transfer);
    std::vector<std::string> tiles;
    for (int i = 4; i >= 0; --i)
        tiles.push_back(write_tile(kScene, 5, i));  // any order
    const auto stitched = stitch(kScene, s, tiles, GetParam());
    ASSERT_TRUE(stitched.has_value()) << stitched.error();
    EXPECT_EQ(*stitched, whole);
}

TEST_P(Stitch, RefusesMissingDuplicatedAndForeignTiles) {
    const Scene s = parse_scene(kScene).value();
    const auto t0 = write_tile(kScene, 3, 0), t1 = write_tile(kScene, 3, 1),
               t2 = write_tile(kScene, 3, 2);
    auto refused = [&](const std::vector<std::string>& tiles, const std::string& why) {
        const auto r = stitch(kScene, s, tiles, GetParam());
        ASSERT_FALSE(r.has_value());
        EXPECT_NE(r.error().find(why), std::string::npos) << r.error();
    };
    refused({t0, t1}, "tile 2 of 3 is missing");
    refused({t0, t1, t1, t2}, "is given twice");
    const std::string other =
        std::string(kScene).replace(std::string(kScene).find("1.2"), 3, "1.3");
    EXPECT_TRUE(stitch(kScene, s, {t0, t1, t2}, GetParam()).has_value());
    const auto foreign = stitch(other, parse_scene(other).value(), {t0, t1, t2}, GetParam());
    ASSERT_FALSE(foreign.has_value());
    EXPECT_NE(foreign.error().find("a tile of another scene"), std::string::npos);
    const auto t5 = write_tile(kScene, 5, 1);
    refused({t0, t5, t2}, "a tile of 5 tiles, not 3");
    std::filesystem::remove(sidecar_path(t2));
    refused({t0, t1, t2}, "is missing");
    const ImageFormat wrong = GetParam() == ImageFormat::png ? ImageFormat::pfm : ImageFormat::png;
    refused({t0, t1}, "");  // wrong format or missing: refused either way
    const auto wrong_format = stitch(kScene, s, {t0}, wrong);
    ASSERT_FALSE(wrong_format.has_value());
    EXPECT_NE(wrong_format.error().find("tiles stitch into"), std::string::npos)
        << wrong_format.error();
}

INSTANTIATE_TEST_SUITE_P(Formats, Stitch, ::testing::Values(ImageFormat::png, ImageFormat::pfm),
                         [](const auto& p) { return p.param == ImageFormat::png ? "png" : "pfm"; });

}  // namespace
}  // namespace tessera::client
