#include "image/png_encoder.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "tessera/image.h"
#include "tessera/image_io.h"

namespace tessera {
namespace {

std::uint32_t big_endian_u32(const std::uint8_t* p) {
    return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
           (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}

// What a strict decoder does, written apart from the encoder: every chunk's length and CRC,
// IHDR, the IDATs joined and inflated by zlib (which checks the Adler-32 and that the stream
// ends where the data does), each row's filter undone. Fails the test on any departure and
// returns the 8-bit rows.
std::vector<std::uint8_t> strict_decode(const std::vector<std::uint8_t>& png, int width, int height,
                                        int* idat_chunks) {
    const std::uint8_t signature[] = {137, 80, 78, 71, 13, 10, 26, 10};
    EXPECT_GE(png.size(), 8u);
    EXPECT_EQ(std::memcmp(png.data(), signature, 8), 0);
    std::vector<std::uint8_t> stream;
    std::vector<std::string> types;
    *idat_chunks = 0;
    std::size_t at = 8;
    while (at + 12 <= png.size()) {
        const std::uint32_t length = big_endian_u32(&png[at]);
        if (at + 12 + length > png.size()) break;
        const std::string type(png.begin() + at + 4, png.begin() + at + 8);
        const std::uint8_t* data = &png[at + 8];
        EXPECT_EQ(crc32_z(0, &png[at + 4], length + 4), big_endian_u32(data + length))
            << "CRC of chunk " << types.size() << " (" << type << ")";
        if (type == "IHDR") {
            EXPECT_EQ(length, 13u);
            EXPECT_EQ(big_endian_u32(data), static_cast<std::uint32_t>(width));
            EXPECT_EQ(big_endian_u32(data + 4), static_cast<std::uint32_t>(height));
            EXPECT_EQ(data[8], 8);   // bits per channel
            EXPECT_EQ(data[9], 2);   // RGB
            EXPECT_EQ(data[10], 0);  // deflate
            EXPECT_EQ(data[11], 0);  // adaptive filters
            EXPECT_EQ(data[12], 0);  // not interlaced
        } else if (type == "IDAT") {
            stream.insert(stream.end(), data, data + length);
            ++*idat_chunks;
        }
        types.push_back(type);
        at += 12 + length;
    }
    EXPECT_EQ(at, png.size()) << "bytes after the last whole chunk";
    EXPECT_FALSE(types.empty());
    if (types.empty()) return {};
    EXPECT_EQ(types.front(), "IHDR");
    EXPECT_EQ(types.back(), "IEND");

    const std::size_t stride = static_cast<std::size_t>(width) * 3;
    std::vector<std::uint8_t> filtered((stride + 1) * height);
    uLongf size = static_cast<uLongf>(filtered.size());
    EXPECT_EQ(uncompress(filtered.data(), &size, stream.data(), static_cast<uLong>(stream.size())),
              Z_OK);
    EXPECT_EQ(size, filtered.size());

    std::vector<std::uint8_t> rgb(stride * height);
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* f = &filtered[(stride + 1) * y];
        EXPECT_EQ(f[0], 1) << "row " << y << ": Sub";
        std::uint8_t* out = &rgb[stride * y];
        for (std::size_t i = 0; i < stride; ++i)
            out[i] = static_cast<std::uint8_t>(f[1 + i] + (i >= 3 ? out[i - 3] : 0));
    }
    return rgb;
}

// Rows of flat runs, gradients and noise, so that deflate finds both runs and none.
Rgb8Image test_pixels(int width, int height) {
    Rgb8Image image{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3)};
    std::uint32_t state = 12345;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            std::uint8_t* p = &image.rgb[(std::size_t(y) * width + x) * 3];
            for (int c = 0; c < 3; ++c) {
                state = state * 1664525u + 1013904223u;
                const int kind = (y / 7) % 3;
                p[c] = static_cast<std::uint8_t>(kind == 0   ? 40 * c
                                                 : kind == 1 ? x + 3 * y + c
                                                             : state >> 24);
            }
        }
    }
    return image;
}

std::vector<std::uint8_t> encode_with(const Rgb8Image& image, unsigned threads) {
    return detail::encode_png_rgb(image.rgb.data(), image.width, image.height, threads);
}

TEST(PngEncoder, BandsDecodeStrictlyAndTheBytesDoNotDependOnTheThreads) {
    // 701 pixels a row: 498 rows a band, so 1500 rows make four bands, the last one short.
    const Rgb8Image image = test_pixels(701, 1500);
    const std::vector<std::uint8_t> one = encode_with(image, 1);
    int idats = 0;
    EXPECT_EQ(strict_decode(one, image.width, image.height, &idats), image.rgb);
    EXPECT_EQ(idats, 1);  // stb_image_write's one IDAT, the four bands' stream inside
    for (unsigned threads : {2u, 3u, 8u}) {
        EXPECT_EQ(encode_with(image, threads), one) << threads << " threads";
    }
    EXPECT_EQ(encode_png(image), one);
    // stb_image's decoder (what decode_png uses) reads the joined bands too.
    const auto decoded = decode_png(std::string(one.begin(), one.end()));
    ASSERT_TRUE(decoded.has_value()) << decoded.error();
    EXPECT_EQ(decoded->rgb, image.rgb);
}

TEST(PngEncoder, OneBandAndRowsWiderThanABand) {
    for (const auto& [width, height] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{400000, 3}}) {
        const Rgb8Image image = test_pixels(width, height);
        const std::vector<std::uint8_t> png = encode_with(image, 2);
        int idats = 0;
        EXPECT_EQ(strict_decode(png, width, height, &idats), image.rgb) << width << "x" << height;
        // A band per row when a row is over 1 MiB (the 400000-wide one); one IDAT always.
        EXPECT_EQ(idats, 1) << width << "x" << height;
    }
}

TEST(PngEncoder, FloatImagesAreTheirEightBitBytesEncoded) {
    // Over several bands of conversion and of deflate.
    Image image(900, 1000);
    for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
            image.set(x, y, {x / 900.0, y / 1000.0, ((x * 7 + y * 13) % 101) / 100.0});
        }
    }
    for (Transfer t : {Transfer::srgb, Transfer::linear}) {
        const std::vector<std::uint8_t> png = encode_png(image, t);
        const Rgb8Image bytes{image.width(), image.height(), to_8bit(image, t)};
        EXPECT_EQ(png, encode_png(bytes));
        int idats = 0;
        EXPECT_EQ(strict_decode(png, image.width(), image.height(), &idats), bytes.rgb);
        EXPECT_EQ(idats, 1);
    }
}

TEST(PngEncoder, RefusesEmptyAndMismatchedImages) {
    EXPECT_THROW(encode_with(Rgb8Image{0, 5, {}}, 1), std::invalid_argument);
    EXPECT_THROW(encode_png(Rgb8Image{2, 2, std::vector<std::uint8_t>(11)}), std::invalid_argument);
    EXPECT_THROW(encode_png(Rgb8Image{-1, 2, {}}), std::invalid_argument);
}

}  // namespace
}  // namespace tessera
