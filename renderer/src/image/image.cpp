#include "tessera/image.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "core/portable_math.h"
#include "tessera/huge_pages.h"

namespace tessera {

Image::Image(int width, int height) : width_(width), height_(height) {
    if (width < 0 || height < 0) throw std::invalid_argument("Image: negative size");
    // Advised into huge pages before it is zeroed: 1920x1080 in floats is 25 MB, and faulted
    // in 4 KiB pages its zeroing took 30 to 50 ms on one thread before any tile started.
    rgb_.reserve(pixel_count() * 3);
    advise_huge_pages(rgb_.data(), rgb_.capacity() * sizeof(float));
    rgb_.assign(pixel_count() * 3, 0.0f);
}

Color Image::at(int x, int y) const {
    assert(x >= 0 && y >= 0 && x < width_ && y < height_);
    const float* p = &rgb_[(static_cast<std::size_t>(y) * width_ + x) * 3];
    return {p[0], p[1], p[2]};
}

void Image::set(int x, int y, const Color& c) {
    assert(x >= 0 && y >= 0 && x < width_ && y < height_);
    float* p = &rgb_[(static_cast<std::size_t>(y) * width_ + x) * 3];
    p[0] = static_cast<float>(c.x);
    p[1] = static_cast<float>(c.y);
    p[2] = static_cast<float>(c.z);
}

// Only the overlap is copied: a tile that hangs over the edge of the image (or lies outside
// it) never writes outside the pixel buffer.
void Image::paste(const Image& source, int x, int y) {
    const int x0 = std::max(x, 0);
    const int y0 = std::max(y, 0);
    const int x1 =
        static_cast<int>(std::min<long long>(width_, static_cast<long long>(x) + source.width_));
    const int y1 =
        static_cast<int>(std::min<long long>(height_, static_cast<long long>(y) + source.height_));
    if (x0 >= x1 || y0 >= y1) return;
    const std::size_t row_floats = static_cast<std::size_t>(x1 - x0) * 3;
    for (int row = y0; row < y1; ++row) {
        const float* from =
            &source.rgb_[(static_cast<std::size_t>(row - y) * source.width_ + (x0 - x)) * 3];
        float* to = &rgb_[(static_cast<std::size_t>(row) * width_ + x0) * 3];
        std::copy_n(from, row_floats, to);
    }
}

Image Image::crop(const Region& r) const {
    if (r.x < 0 || r.y < 0 || r.width < 0 || r.height < 0 || r.x > width_ - r.width ||
        r.y > height_ - r.height) {
        throw std::out_of_range("Image::crop: region outside the image");
    }
    Image out(r.width, r.height);
    const std::size_t row_floats = static_cast<std::size_t>(r.width) * 3;
    for (int row = 0; row < r.height; ++row) {
        const float* from = &rgb_[(static_cast<std::size_t>(r.y + row) * width_ + r.x) * 3];
        std::copy_n(from, row_floats, &out.rgb_[static_cast<std::size_t>(row) * row_floats]);
    }
    return out;
}

namespace {

// The defining formula, in double: the transfer curve, then round half up. Only the tables
// below call it; every conversion goes through them.
int code_by_formula(float linear, Transfer transfer) {
    const double x = std::clamp(static_cast<double>(linear), 0.0, 1.0);
    double v = x;
    if (transfer == Transfer::srgb) {
        v = x < 0.0031308 ? 12.92 * x : 1.055 * detail::portable_pow(x, 1.0 / 2.4) - 0.055;
    }
    return std::clamp(static_cast<int>(std::floor(v * 255.0 + 0.5)), 0, 255);
}

// The 8-bit codes by thresholds found with the formula itself, looked up on the float's bits:
// the formula's answer for every float, fast (docs/architecture.md, "8-bit codes by table").
constexpr std::uint32_t kOneBits = 0x3f800000u;  // 1.0f
constexpr std::uint32_t kInfBits = 0x7f800000u;  // +inf
constexpr int kBucketShift = 15;

struct CodeTable {
    std::array<std::uint32_t, 257> threshold{};  // [k]: bits of the smallest float with code k
    std::array<std::uint8_t, (kOneBits >> kBucketShift) + 1> bucket_code{};

    explicit CodeTable(Transfer transfer) {
        for (int k = 1; k <= 255; ++k) {
            std::uint32_t lo = 0, hi = kOneBits;  // code(lo) < k <= code(hi)
            while (hi - lo > 1) {
                const std::uint32_t mid = lo + (hi - lo) / 2;
                (code_by_formula(std::bit_cast<float>(mid), transfer) >= k ? hi : lo) = mid;
            }
            threshold[k] = hi;
        }
        threshold[256] = 0xffffffffu;  // a sentinel no value reaches
        int code = 0;
        for (std::uint32_t b = 0; b < bucket_code.size(); ++b) {
            while (threshold[code + 1] <= b << kBucketShift) {
                ++code;
            }
            bucket_code[b] = static_cast<std::uint8_t>(code);
            assert(threshold[std::min(code + 2, 256)] >= (b + 1) << kBucketShift);
        }
    }

    std::uint8_t operator()(float linear) const {
        const std::uint32_t bits = std::bit_cast<std::uint32_t>(linear);
        // One unsigned comparison keeps (0, 1) on the fast path; zero, negatives (sign bit
        // set), NaN, 1 and above take the other.
        if (bits - 1 < kOneBits - 1) {
            const int code = bucket_code[bits >> kBucketShift];
            return static_cast<std::uint8_t>(code + (bits >= threshold[code + 1] ? 1 : 0));
        }
        return bits >= kOneBits && bits <= kInfBits ? 255 : 0;
    }
};

const CodeTable& code_table(Transfer transfer) {
    static const CodeTable srgb(Transfer::srgb);
    static const CodeTable linear(Transfer::linear);
    return transfer == Transfer::srgb ? srgb : linear;
}

}  // namespace

std::uint8_t to_8bit(float linear, Transfer transfer) {
    return code_table(transfer)(linear);
}

void to_8bit(const float* linear, std::size_t count, std::uint8_t* out, Transfer transfer) {
    const CodeTable& table = code_table(transfer);
    for (std::size_t i = 0; i < count; ++i)
        out[i] = table(linear[i]);
}

std::vector<std::uint8_t> to_8bit(const Image& image, Transfer transfer) {
    const std::size_t n = image.pixel_count() * 3;
    std::vector<std::uint8_t> bytes(n);
    // Plain pointers: a byte store through the vector could alias its own data pointer,
    // which the compiler would then reload at every step.
    const float* rgb = image.data();
    std::uint8_t* out = bytes.data();
    auto convert = [&](std::size_t begin, std::size_t end) {
        to_8bit(rgb + begin, end - begin, out + begin, transfer);
    };
    // A large image in two halves at once: the values do not depend on each other.
    constexpr std::size_t kParallelAbove = 3 << 20;
    if (n < kParallelAbove || std::thread::hardware_concurrency() < 2) {
        convert(0, n);
        return bytes;
    }
    std::thread other(convert, n / 2, n);
    convert(0, n / 2);
    other.join();
    return bytes;
}

}  // namespace tessera
