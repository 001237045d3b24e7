// The bounds on a server's tile answer: the real encoder's worst case fits, headers of another
// size are refused before decoding.
#include "tessera/client/tile_answer.h"

#include <gtest/gtest.h>

#include <random>

#include "tessera/image_io.h"

namespace tessera::client {
namespace {

std::string as_text(const std::vector<std::uint8_t>& v) {
    return {v.begin(), v.end()};
}

Rgb8Image noise(int w, int h) {
    std::mt19937 rng(7);
    Rgb8Image im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
    for (auto& b : im.rgb)
        b = static_cast<std::uint8_t>(rng());
    return im;
}

TEST(TileAnswer, IncompressibleTilesFitTheirBound) {
    // Noise does not compress: the encoder's output is near the raw size, the worst case.
    for (const auto& [w, h] : {std::pair{1, 1}, {64, 64}, {333, 77}, {1024, 700}}) {
        const auto png = encode_png(noise(w, h));
        EXPECT_LE(png.size(), max_tile_bytes(ImageFormat::png, w, h)) << w << "x" << w;
        EXPECT_FALSE(check_tile_header(ImageFormat::png, as_text(png), w, h));
        const auto pfm = encode_pfm(Image(w, h));
        EXPECT_LE(pfm.size(), max_tile_bytes(ImageFormat::pfm, w, h));
        EXPECT_FALSE(check_tile_header(ImageFormat::pfm, as_text(pfm), w, h));
    }
    // And the bound is of the raw size's order, not a blank cheque.
    EXPECT_LT(max_tile_bytes(ImageFormat::png, 1024, 1024), 1024u * 1024 * 3 * 5 / 4);
}

TEST(TileAnswer, AHeaderOfAnotherSizeIsRefused) {
    const std::string png = as_text(encode_png(noise(16, 8)));
    EXPECT_EQ(check_tile_header(ImageFormat::png, png, 16, 9).value_or(""),
              "a PNG of 16x8 pixels, not the 16x9 asked for");
    EXPECT_EQ(check_tile_header(ImageFormat::png, png.substr(0, 20), 16, 8).value_or(""),
              "not a PNG file (no signature and IHDR)");
    EXPECT_TRUE(check_tile_header(ImageFormat::png, "GIF89a...", 16, 8));
    EXPECT_EQ(check_tile_header(ImageFormat::pfm, "PF\n100000 100000\n-1.0\n", 16, 8).value_or(""),
              "a PFM of 100000x100000 pixels, not the 16x8 asked for");
    EXPECT_TRUE(check_tile_header(ImageFormat::pfm, "PF\nx 8\n-1.0\n", 16, 8));
    EXPECT_TRUE(check_tile_header(ImageFormat::pfm, "Pf\n16 8\n-1.0\n", 16, 8));
    EXPECT_FALSE(check_tile_header(ImageFormat::pfm, "PF 16  8\n-1.0\n", 16, 8));
}

}  // namespace
}  // namespace tessera::client
