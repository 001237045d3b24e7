#include "tessera/image.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace tessera {
namespace {

// The defining formula, written out again here so that the library's tables are checked
// against an independent copy: clamp (NaN to 0), the curve, round half up.
int formula(float linear, Transfer transfer) {
    double x = std::isnan(linear) ? 0.0 : static_cast<double>(linear);
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    const double v = transfer == Transfer::linear ? x
                     : x < 0.0031308              ? 12.92 * x
                                                  : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
    return static_cast<int>(std::floor(v * 255 + 0.5));
}

// The linear value at which the formula steps from code k - 1 to k (k - 0.5 after scaling).
double step_point(int k, Transfer transfer) {
    const double v = (k - 0.5) / 255;
    if (transfer == Transfer::linear) return v;
    return v < 12.92 * 0.0031308 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

constexpr Transfer kTransfers[] = {Transfer::srgb, Transfer::linear};

TEST(Image, ToEightBitEndsAndMiddle) {
    for (Transfer t : kTransfers) {
        EXPECT_EQ(to_8bit(0.0f, t), 0);
        EXPECT_EQ(to_8bit(1.0f, t), 255);
    }
    EXPECT_EQ(to_8bit(0.5f, Transfer::linear), 128);  // 127.5 rounds up
    EXPECT_EQ(to_8bit(0.5f, Transfer::srgb), 188);    // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
    EXPECT_EQ(to_8bit(0.18f, Transfer::srgb), 118);   // middle grey
}

TEST(Image, ToEightBitSrgbLinearSegment) {
    // Below 0.0031308 the curve is 12.92 x: code 1 starts at 0.5 / (12.92 * 255) = 1.5176e-4.
    EXPECT_EQ(to_8bit(1.517e-4f, Transfer::srgb), 0);
    EXPECT_EQ(to_8bit(1.518e-4f, Transfer::srgb), 1);
    // At the junction both pieces give 10.31: code 10 either side.
    EXPECT_EQ(to_8bit(std::nextafter(0.0031308f, 0.0f), Transfer::srgb), 10);
    EXPECT_EQ(to_8bit(0.0031308f, Transfer::srgb), 10);
    EXPECT_EQ(to_8bit(std::nextafter(0.0031308f, 1.0f), Transfer::srgb), 10);
    // Linear: code 1 starts at 0.5 / 255.
    EXPECT_EQ(to_8bit(std::nextafter(0.5f / 255, 0.0f), Transfer::linear), 0);
    EXPECT_EQ(to_8bit(0.5f / 255 + 1e-7f, Transfer::linear), 1);
}

TEST(Image, ToEightBitClampsOutOfRangeAndNaN) {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (Transfer t : kTransfers) {
        EXPECT_EQ(to_8bit(-0.0f, t), 0);
        EXPECT_EQ(to_8bit(-0.25f, t), 0);
        EXPECT_EQ(to_8bit(-inf, t), 0);
        EXPECT_EQ(to_8bit(std::numeric_limits<float>::denorm_min(), t), 0);
        EXPECT_EQ(to_8bit(std::nextafter(1.0f, 2.0f), t), 255);
        EXPECT_EQ(to_8bit(7.5f, t), 255);
        EXPECT_EQ(to_8bit(inf, t), 255);
        EXPECT_EQ(to_8bit(nan, t), 0);
        EXPECT_EQ(to_8bit(-nan, t), 0);
        EXPECT_EQ(to_8bit(std::bit_cast<float>(0x7fffffffu), t), 0);  // NaN, largest payload
        EXPECT_EQ(to_8bit(std::bit_cast<float>(0x7f800001u), t), 0);  // NaN, smallest payload
    }
}

// Where rounding can go either way: every float within 256 steps of each code's step point.
TEST(Image, ToEightBitEqualsFormulaAtEveryStep) {
    for (Transfer t : kTransfers) {
        for (int k = 1; k <= 255; ++k) {
            const std::uint32_t centre =
                std::bit_cast<std::uint32_t>(static_cast<float>(step_point(k, t)));
            for (std::uint32_t bits = centre - 256; bits <= centre + 256; ++bits) {
                const float f = std::bit_cast<float>(bits);
                ASSERT_EQ(to_8bit(f, t), formula(f, t)) << "k " << k << ", f " << f;
            }
        }
    }
}

// Everywhere else, a sample of all floats in [0, 1] spread over every exponent.
TEST(Image, ToEightBitEqualsFormulaOverAllFloats) {
    const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
    for (Transfer t : kTransfers) {
        for (std::uint32_t bits = 0; bits <= one; bits += 997) {
            const float f = std::bit_cast<float>(bits);
            ASSERT_EQ(to_8bit(f, t), formula(f, t)) << "f " << f;
        }
    }
}

TEST(Image, ToEightBitImageIsRowMajorRgb) {
    Image image(3, 2);
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x)
            image.set(x, y, {x * 0.25, y * 0.5, (x + y) * 0.1});
    }
    for (Transfer t : kTransfers) {
        const std::vector<std::uint8_t> bytes = to_8bit(image, t);
        ASSERT_EQ(bytes.size(), 3u * 2 * 3);
        for (int y = 0; y < 2; ++y) {
            for (int x = 0; x < 3; ++x) {
                const Color c = image.at(x, y);
                const std::size_t i = (static_cast<std::size_t>(y) * 3 + x) * 3;
                EXPECT_EQ(bytes[i + 0], to_8bit(static_cast<float>(c.x), t));
                EXPECT_EQ(bytes[i + 1], to_8bit(static_cast<float>(c.y), t));
                EXPECT_EQ(bytes[i + 2], to_8bit(static_cast<float>(c.z), t));
            }
        }
    }
}

TEST(Image, StartsBlackAndStoresFloats) {
    Image image(4, 3);
    EXPECT_EQ(image.width(), 4);
    EXPECT_EQ(image.height(), 3);
    EXPECT_EQ(image.pixel_count(), 12u);
    for (int i = 0; i < 36; ++i)
        EXPECT_EQ(image.data()[i], 0.0f);

    image.set(2, 1, {0.1, 0.2, 0.3});
    EXPECT_EQ(image.at(2, 1), (Color{0.1f, 0.2f, 0.3f}));  // rounded to float
    const float* p = image.data() + (1 * 4 + 2) * 3;
    EXPECT_EQ(p[0], 0.1f);
    EXPECT_EQ(p[1], 0.2f);
    EXPECT_EQ(p[2], 0.3f);

    EXPECT_EQ(Image().pixel_count(), 0u);
    EXPECT_THROW(Image(-1, 2), std::invalid_argument);
}

Image numbered(int width, int height) {
    Image image(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x)
            image.set(x, y, {double(x), double(y), x * 100.0 + y});
    }
    return image;
}

TEST(Image, CropTakesTheRegion) {
    const Image image = numbered(5, 4);
    const Image piece = image.crop({1, 2, 3, 2});
    ASSERT_EQ(piece.width(), 3);
    ASSERT_EQ(piece.height(), 2);
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x)
            EXPECT_EQ(piece.at(x, y), image.at(x + 1, y + 2));
    }
    EXPECT_EQ(image.crop({0, 0, 5, 4}), image);
    EXPECT_THROW(image.crop({3, 0, 3, 1}), std::out_of_range);
    EXPECT_THROW(image.crop({0, -1, 1, 1}), std::out_of_range);
    EXPECT_THROW(image.crop({0, 0, 1, 5}), std::out_of_range);
}

TEST(Image, PastePutsTheSourceAtItsPlace) {
    const Image whole = numbered(6, 5);
    Image rebuilt(6, 5);
    for (int y = 0; y < 5; y += 2) {
        for (int x = 0; x < 6; x += 4) {
            const Region tile{x, y, std::min(4, 6 - x), std::min(2, 5 - y)};
            rebuilt.paste(whole.crop(tile), x, y);
        }
    }
    EXPECT_EQ(rebuilt, whole);
}

TEST(Image, PasteClipsAtTheEdges) {
    Image target(3, 3);
    const Image source = numbered(2, 2);
    target.paste(source, 2, -1);  // only source pixel (0, 1) lands, at (2, 0)
    EXPECT_EQ(target.at(2, 0), source.at(0, 1));
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 3; ++x) {
            if (x != 2 || y != 0) {
                EXPECT_EQ(target.at(x, y), Color{}) << x << "," << y;
            }
        }
    }
    Image untouched(3, 3);
    untouched.paste(source, 3, 0);
    untouched.paste(source, -2, 0);
    untouched.paste(source, 0, 7);
    EXPECT_EQ(untouched, Image(3, 3));
}

}  // namespace
}  // namespace tessera
