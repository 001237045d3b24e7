#include "tessera/image_io.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>

#include "core/rgb8_decoder.h"
#include "image/bands.h"
#include "image/png_encoder.h"
#include "tessera/huge_pages.h"

namespace tessera {

namespace {

// A float's bytes in the given order.
void put_float(std::uint8_t* out, float f, bool little_endian) {
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
    for (int i = 0; i < 4; ++i) {
        out[little_endian ? i : 3 - i] = static_cast<std::uint8_t>(bits >> (8 * i));
    }
}

float get_float(const std::uint8_t* in, bool little_endian) {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) {
        bits |= static_cast<std::uint32_t>(in[little_endian ? i : 3 - i]) << (8 * i);
    }
    return std::bit_cast<float>(bits);
}

// Reads the PFM header: "PF", width, height and scale, separated by whitespace (any run of
// it; Netpbm writers use newlines, some use spaces), then exactly one whitespace byte before
// the pixels.
class PfmHeaderReader {
  public:
    explicit PfmHeaderReader(std::string_view bytes) : bytes_(bytes) {}

    std::size_t position() const { return pos_; }

    bool skip_whitespace() {
        const std::size_t start = pos_;
        while (pos_ < bytes_.size() && is_space(bytes_[pos_])) {
            ++pos_;
        }
        return pos_ > start;
    }

    // The next run of non-whitespace characters (at most 64, which is plenty for a number).
    std::string_view token() {
        const std::size_t start = pos_;
        while (pos_ < bytes_.size() && !is_space(bytes_[pos_]) && pos_ - start < 64) {
            ++pos_;
        }
        return bytes_.substr(start, pos_ - start);
    }

    bool at_space() const { return pos_ < bytes_.size() && is_space(bytes_[pos_]); }
    char peek(std::size_t ahead = 0) const {
        return pos_ + ahead < bytes_.size() ? bytes_[pos_ + ahead] : '\0';
    }
    void advance() { ++pos_; }

  private:
    static bool is_space(char c) {
        return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
    }

    std::string_view bytes_;
    std::size_t pos_ = 0;
};

// A positive decimal size, or 0 if the token is not one.
long long parse_size(std::string_view token) {
    long long value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size() || value <= 0) return 0;
    return value;
}

// The largest side and pixel count decode_pfm accepts: far beyond any render, small enough
// that width * height * 12 bytes cannot overflow.
constexpr long long kMaxPfmSide = 1 << 20;
constexpr long long kMaxPfmPixels = 1LL << 28;

}  // namespace

Expected<Rgb8Image, std::string> decode_png(std::string_view bytes) {
    auto pixels = detail::decode_rgb8(bytes, detail::Rgb8Formats::png, std::int64_t{1} << 28);
    if (!pixels) {
        switch (pixels.error().kind) {
            case detail::Rgb8Error::Kind::too_many_bytes:
                return Unexpected{std::string("PNG: too large")};
            case detail::Rgb8Error::Kind::too_many_pixels:
                return Unexpected{std::string("PNG: image too large")};
            case detail::Rgb8Error::Kind::not_an_image:
            case detail::Rgb8Error::Kind::undecodable:
                return Unexpected{"PNG: " + pixels.error().detail};
        }
    }
    return Rgb8Image{pixels->width, pixels->height, std::move(pixels->rgb)};
}

std::vector<std::uint8_t> encode_pfm(const Image& image) {
    const std::string header =
        "PF\n" + std::to_string(image.width()) + " " + std::to_string(image.height()) + "\n-1.0\n";
    const std::size_t row_floats = static_cast<std::size_t>(image.width()) * 3;
    std::vector<std::uint8_t> out(header.size() + image.pixel_count() * 3 * 4);
    std::memcpy(out.data(), header.data(), header.size());
    std::uint8_t* p = out.data() + header.size();
    for (int y = image.height() - 1; y >= 0; --y) {
        const float* row = image.data() + static_cast<std::size_t>(y) * row_floats;
        for (std::size_t i = 0; i < row_floats; ++i, p += 4) {
            put_float(p, row[i], true);
        }
    }
    return out;
}

std::vector<std::uint8_t> encode(const Image& image, ImageFormat format, Transfer transfer,
                                 int threads) {
    switch (format) {
        case ImageFormat::png:
            return encode_png(image, transfer, threads);
        case ImageFormat::pfm:
            return encode_pfm(image);
    }
    throw std::invalid_argument("encode: unknown image format");
}

Expected<Image, std::string> decode_pfm(std::string_view bytes) {
    auto fail = [](std::string why) { return Unexpected{"PFM: " + std::move(why)}; };

    PfmHeaderReader in(bytes);
    const std::string_view magic = in.token();
    if (magic == "Pf") return fail("grayscale (\"Pf\") is not supported, only RGB (\"PF\")");
    if (magic != "PF") return fail("not a PFM file (it does not start with \"PF\")");

    if (!in.skip_whitespace()) return fail("expected whitespace after \"PF\"");
    const std::string_view width_token = in.token();
    const long long width = parse_size(width_token);
    if (width == 0) return fail("bad width \"" + std::string(width_token) + "\"");
    if (!in.skip_whitespace()) return fail("expected whitespace after the width");
    const std::string_view height_token = in.token();
    const long long height = parse_size(height_token);
    if (height == 0) return fail("bad height \"" + std::string(height_token) + "\"");
    if (width > kMaxPfmSide || height > kMaxPfmSide || width * height > kMaxPfmPixels) {
        return fail("image too large (" + std::to_string(width) + "x" + std::to_string(height) +
                    ")");
    }
    if (!in.skip_whitespace()) return fail("expected whitespace after the height");
    const std::string_view scale_token = in.token();
    double scale = 0;
    const auto [end, ec] =
        std::from_chars(scale_token.data(), scale_token.data() + scale_token.size(), scale);
    if (ec != std::errc() || end != scale_token.data() + scale_token.size() ||
        !std::isfinite(scale) || scale == 0) {
        return fail("bad scale \"" + std::string(scale_token) + "\" (a nonzero number)");
    }
    // The scale's sign gives the byte order; its magnitude is ignored (we write -1.0).
    const bool little_endian = scale < 0;

    // Exactly one whitespace byte ends the header: the pixels may start with a byte that
    // looks like whitespace. A "\r\n" (a header written in text mode on Windows) is taken
    // as one when the data size says so.
    if (!in.at_space()) return fail("expected whitespace after the scale");
    const std::size_t data_bytes = static_cast<std::size_t>(width * height) * 12;
    if (in.peek() == '\r' && in.peek(1) == '\n' && bytes.size() - in.position() == data_bytes + 2) {
        in.advance();
    }
    in.advance();
    const std::size_t available = bytes.size() - in.position();
    if (available < data_bytes) {
        return fail("truncated: " + std::to_string(data_bytes) + " bytes of pixels expected, " +
                    std::to_string(available) + " found");
    }
    if (available > data_bytes) {
        return fail(std::to_string(available - data_bytes) + " bytes after the pixels");
    }

    Image image(static_cast<int>(width), static_cast<int>(height));
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + in.position());
    const std::size_t row_floats = static_cast<std::size_t>(width) * 3;
    for (long long y = height - 1; y >= 0; --y) {
        float* row = image.data() + static_cast<std::size_t>(y) * row_floats;
        for (std::size_t i = 0; i < row_floats; ++i, p += 4) {
            row[i] = get_float(p, little_endian);
        }
    }
    return image;
}

namespace {

unsigned encoding_threads(int threads) {
    return threads > 0 ? static_cast<unsigned>(threads)
                       : std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Rgb8Image& image, int threads) {
    if (image.width <= 0 || image.height <= 0) {
        throw std::invalid_argument("encode_png: empty image");
    }
    const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
    if (image.rgb.size() != stride * static_cast<std::size_t>(image.height)) {
        throw std::invalid_argument("encode_png: pixel count does not match the size");
    }
    return detail::encode_png_rgb(image.rgb.data(), image.width, image.height,
                                  encoding_threads(threads));
}

// Converted in bands of rows on the encoder's threads: one thread's conversion of 1920x1080
// would be a third of the encoding.
std::vector<std::uint8_t> encode_png(const Image& image, Transfer transfer, int threads) {
    if (image.width() <= 0 || image.height() <= 0) {
        throw std::invalid_argument("encode_png: empty image");
    }
    const std::size_t stride = static_cast<std::size_t>(image.width()) * 3;
    constexpr int kRowsPerBand = 64;
    // Not zeroed, and in huge pages: every byte is written by the bands below, and a fresh
    // 6 MB zeroed on one thread, page by page, took longer than converting it.
    const std::size_t bytes = stride * static_cast<std::size_t>(image.height());
    const std::unique_ptr<std::uint8_t[]> rgb(new std::uint8_t[bytes]);
    advise_huge_pages(rgb.get(), bytes);
    struct NoState {};
    detail::run_in_bands<NoState>(
        (image.height() + kRowsPerBand - 1) / kRowsPerBand, encoding_threads(threads),
        [&](NoState&, int band) {
            const std::size_t y0 = static_cast<std::size_t>(band) * kRowsPerBand;
            const std::size_t y1 =
                std::min<std::size_t>(y0 + kRowsPerBand, static_cast<std::size_t>(image.height()));
            to_8bit(image.data() + stride * y0, stride * (y1 - y0), rgb.get() + stride * y0,
                    transfer);
        });
    return detail::encode_png_rgb(rgb.get(), image.width(), image.height(),
                                  encoding_threads(threads));
}

}  // namespace tessera
