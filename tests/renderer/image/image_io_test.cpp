#include "tessera/image_io.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

// The decoder is only for checking what the encoder wrote; file-local, PNG only.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace tessera {
namespace {

std::string as_string(const std::vector<std::uint8_t>& bytes) {
    return std::string(bytes.begin(), bytes.end());
}

std::uint32_t big_endian_u32(const std::uint8_t* p) {
    return (static_cast<std::uint32_t>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3];
}

// Every pixel different, with values a float cannot hide behind rounding.
Image test_image(int width, int height) {
    Image image(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            image.set(
                x, y,
                {x / (width - 0.5), y / (height - 0.5), 1.7 * (x + y) / (width + height) - 0.3});
        }
    }
    return image;
}

bool same_bits(const Image& a, const Image& b) {
    return a.width() == b.width() && a.height() == b.height() &&
           std::memcmp(a.data(), b.data(), a.pixel_count() * 3 * sizeof(float)) == 0;
}

TEST(ImageIo, PfmHeader) {
    const std::vector<std::uint8_t> pfm = encode_pfm(Image(3, 2));
    const std::string header = "PF\n3 2\n-1.0\n";
    ASSERT_EQ(pfm.size(), header.size() + 3 * 2 * 3 * 4);
    EXPECT_EQ(as_string(pfm).substr(0, header.size()), header);
}

TEST(ImageIo, PfmIsLittleEndianBottomRowFirst) {
    Image image(2, 2);
    image.set(0, 0, {1, 2, 3});  // top row
    image.set(1, 0, {4, 5, 6});
    image.set(0, 1, {7, 8, 9});  // bottom row
    image.set(1, 1, {10, 11, 12});
    const std::vector<std::uint8_t> pfm = encode_pfm(image);
    const std::size_t header = std::string("PF\n2 2\n-1.0\n").size();
    ASSERT_EQ(pfm.size(), header + 48);
    const float expected[] = {7, 8, 9, 10, 11, 12, 1, 2, 3, 4, 5, 6};
    for (int i = 0; i < 12; ++i) {
        const std::uint32_t bits = std::bit_cast<std::uint32_t>(expected[i]);
        for (int b = 0; b < 4; ++b) {
            EXPECT_EQ(pfm[header + 4 * i + b], static_cast<std::uint8_t>(bits >> (8 * b)))
                << "float " << i << " byte " << b;
        }
    }
}

TEST(ImageIo, PfmRoundTripIsBitExact) {
    Image image = test_image(7, 5);
    // Values that only a bit-exact path keeps.
    float* p = image.data();
    p[0] = -0.0f;
    p[1] = std::numeric_limits<float>::denorm_min();
    p[2] = std::numeric_limits<float>::infinity();
    p[3] = -std::numeric_limits<float>::max();
    p[4] = std::bit_cast<float>(0x7fc01234u);  // a NaN with a payload
    p[5] = 1e-30f;
    const std::vector<std::uint8_t> pfm = encode_pfm(image);
    const auto decoded = decode_pfm(as_string(pfm));
    ASSERT_TRUE(decoded) << decoded.error();
    EXPECT_TRUE(same_bits(*decoded, image));
    EXPECT_EQ(encode(image, ImageFormat::pfm, Transfer::srgb), pfm);
}

TEST(ImageIo, PfmDecodesBigEndianAndLooseWhitespace) {
    // A one-pixel big-endian file (positive scale), header fields split by odd whitespace.
    std::string bytes = "PF \t2\r\n 1\n\n1.000000\n";
    const float values[] = {0.25f, -2.0f, 1e10f, 3.0f, 0.0f, 0.5f};
    for (float v : values) {
        const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
        for (int b = 3; b >= 0; --b)
            bytes.push_back(static_cast<char>(bits >> (8 * b)));
    }
    const auto decoded = decode_pfm(bytes);
    ASSERT_TRUE(decoded) << decoded.error();
    ASSERT_EQ(decoded->width(), 2);
    ASSERT_EQ(decoded->height(), 1);
    for (int i = 0; i < 6; ++i)
        EXPECT_EQ(decoded->data()[i], values[i]);
}

TEST(ImageIo, PfmPixelsMayStartWithAWhitespaceByte) {
    Image image(1, 1);
    image.data()[0] = std::bit_cast<float>(0x4142200au);  // first byte '\n', then ' '
    const auto decoded = decode_pfm(as_string(encode_pfm(image)));
    ASSERT_TRUE(decoded) << decoded.error();
    EXPECT_TRUE(same_bits(*decoded, image));
}

TEST(ImageIo, PfmAcceptsACrLfHeader) {
    std::string bytes = "PF\r\n1 1\r\n-1.0\r\n" + std::string(12, '\0');
    const auto decoded = decode_pfm(bytes);
    ASSERT_TRUE(decoded) << decoded.error();
    EXPECT_EQ(decoded->width(), 1);
}

void expect_refused(const std::string& bytes, const std::string& why) {
    const auto decoded = decode_pfm(bytes);
    ASSERT_FALSE(decoded) << "accepted: " << bytes.substr(0, 40);
    EXPECT_NE(decoded.error().find(why), std::string::npos)
        << "error \"" << decoded.error() << "\" does not say \"" << why << "\"";
}

TEST(ImageIo, PfmDecodeErrors) {
    const std::string pixel(12, '\0');
    expect_refused("", "not a PFM");
    expect_refused("P6\n1 1\n255\n", "not a PFM");
    expect_refused("PF", "whitespace after \"PF\"");
    expect_refused("Pf\n1 1\n-1.0\n" + std::string(4, '\0'), "grayscale");
    expect_refused("PF\nx 1\n-1.0\n" + pixel, "bad width");
    expect_refused("PF\n0 1\n-1.0\n", "bad width");
    expect_refused("PF\n-1 1\n-1.0\n" + pixel, "bad width");
    expect_refused("PF\n1.5 1\n-1.0\n" + pixel, "bad width");
    expect_refused("PF\n1 0\n-1.0\n", "bad height");
    expect_refused("PF\n1 1\n0\n" + pixel, "bad scale");
    expect_refused("PF\n1 1\nnan\n" + pixel, "bad scale");
    expect_refused("PF\n1 1\n-1.0x\n" + pixel, "bad scale");
    expect_refused("PF\n1 1\n-1.0", "whitespace after the scale");
    expect_refused("PF\n2 1\n-1.0\n" + pixel, "truncated");
    expect_refused("PF\n1 1\n-1.0\n" + pixel.substr(1), "truncated");
    expect_refused("PF\n1 1\n-1.0\n" + pixel + "x", "after the pixels");
    expect_refused("PF\n100000000 100000000\n-1.0\n", "too large");
    expect_refused("PF\n99999999999999999999999 1\n-1.0\n", "bad width");
    // Within the limits but with no data: refused without allocating the image.
    expect_refused("PF\n16384 16384\n-1.0\n", "truncated");
}

TEST(ImageIo, PngSignatureAndSize) {
    const std::vector<std::uint8_t> png = encode_png(Image(640, 480), Transfer::srgb);
    const std::uint8_t signature[] = {137, 80, 78, 71, 13, 10, 26, 10};
    ASSERT_GT(png.size(), 33u);
    EXPECT_EQ(std::memcmp(png.data(), signature, 8), 0);
    EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
    EXPECT_EQ(big_endian_u32(&png[16]), 640u);
    EXPECT_EQ(big_endian_u32(&png[20]), 480u);
    EXPECT_EQ(png[24], 8);          // bit depth
    EXPECT_EQ(png[25], 2);          // colour type: RGB
    EXPECT_LT(png.size(), 10000u);  // black compresses to almost nothing
}

TEST(ImageIo, PngDecodesToTheEightBitBytes) {
    for (Transfer t : {Transfer::srgb, Transfer::linear}) {
        const Image image = test_image(37, 23);  // odd sizes: no row padding assumed
        const std::vector<std::uint8_t> png = encode_png(image, t);
        EXPECT_EQ(encode(image, ImageFormat::png, t), png);
        int width = 0, height = 0, channels = 0;
        stbi_uc* pixels = stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &width,
                                                &height, &channels, 3);
        ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
        EXPECT_EQ(width, 37);
        EXPECT_EQ(height, 23);
        EXPECT_EQ(channels, 3);
        const std::vector<std::uint8_t> expected = to_8bit(image, t);
        EXPECT_EQ(std::vector<std::uint8_t>(pixels, pixels + expected.size()), expected);
        stbi_image_free(pixels);
    }
}

TEST(ImageIo, PngRefusesAnEmptyImage) {
    EXPECT_THROW(encode_png(Image(0, 4), Transfer::srgb), std::invalid_argument);
}

}  // namespace
}  // namespace tessera
