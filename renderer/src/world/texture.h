// A texture as shading reads it: linear RGB, looked up with bilinear filtering.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/portable_math.h"
#include "tessera/scene.h"

namespace tessera::detail {

inline constexpr std::uint32_t kNoTexture = 0xffffffffu;

// The linear value of each 8-bit sRGB code, by the sRGB formula (computed with portable_pow:
// the same bits on every machine).
inline const std::array<float, 256>& srgb_to_linear_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            const double c = i / 255.0;
            t[i] = static_cast<float>(c <= 0.04045 ? c / 12.92
                                                   : portable_pow((c + 0.055) / 1.055, 2.4));
        }
        return t;
    }();
    return table;
}

struct WorldTexture {
    std::uint32_t width = 0, height = 0;
    std::vector<float> linear;  // 3 a texel, row 0 at the top

    explicit WorldTexture(const Texture& t)
        : width(static_cast<std::uint32_t>(t.width)),
          height(static_cast<std::uint32_t>(t.height)),
          linear(t.rgb.size()) {
        const auto& table = srgb_to_linear_table();
        for (std::size_t i = 0; i < t.rgb.size(); ++i)
            linear[i] = table[t.rgb[i]];
    }

    // The colour at texture coordinates (u, v): v = 0 is the image's bottom row, as OBJ's vt
    // has it; the texture repeats beyond [0, 1] (MTL's default, -clamp off); texel centres
    // at ((i + 1/2) / width, (j + 1/2) / height); bilinear between the four nearest, in
    // linear light.
    Color at(double u, double v) const {
        const double x = u * width - 0.5;
        const double y = (1 - v) * height - 0.5;
        double fx = 0, fy = 0;
        const std::uint32_t x0 = wrap(x, width, fx), y0 = wrap(y, height, fy);
        const std::uint32_t x1 = x0 + 1 == width ? 0 : x0 + 1;
        const std::uint32_t y1 = y0 + 1 == height ? 0 : y0 + 1;
        const Color top = (1 - fx) * texel(x0, y0) + fx * texel(x1, y0);
        const Color bottom = (1 - fx) * texel(x0, y1) + fx * texel(x1, y1);
        return (1 - fy) * top + fy * bottom;
    }

    Color texel(std::uint32_t x, std::uint32_t y) const {
        const float* p = &linear[(static_cast<std::size_t>(y) * width + x) * 3];
        return {p[0], p[1], p[2]};
    }

  private:
    // floor(t) modulo n, and the fraction t - floor(t) in `frac`; t not finite: texel 0.
    static std::uint32_t wrap(double t, std::uint32_t n, double& frac) {
        if (!(std::fabs(t) < 0x1p52)) {
            frac = 0;
            return 0;
        }
        double whole = std::floor(t);
        frac = t - whole;
        double m = std::fmod(whole, static_cast<double>(n));
        if (m < 0) m += n;
        return static_cast<std::uint32_t>(m);
    }
};

}  // namespace tessera::detail
