#include "tessera/client/tile_answer.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>

namespace tessera::client {
namespace {

std::uint32_t get_u32(std::string_view b, std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k)
        v = (v << 8) | static_cast<unsigned char>(b[at + k]);
    return v;
}

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

std::string size_text(long long w, long long h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

std::size_t max_tile_bytes(ImageFormat format, int width, int height) {
    const std::size_t w = static_cast<std::size_t>(std::max(width, 0));
    const std::size_t h = static_cast<std::size_t>(std::max(height, 0));
    if (format == ImageFormat::pfm) {
        // Three 4-byte floats a pixel, and a header of "PF", two sizes and a scale: three
        // tokens that decode_pfm takes up to 64 characters each, with their separators.
        return w * h * 12 + 256;
    }
    // PNG, 8-bit RGB: the raw stream is a filter byte and 3 bytes a pixel per row. zlib's
    // deflateBound for any settings (raw + raw/8 + raw/64 + 5) bounds what any zlib deflate
    // makes of it (stored blocks cost 5 bytes in 16 KiB); then the zlib header and Adler-32,
    // 12 bytes a chunk for IDAT chunks of 8 KiB or more (ours are 1 MiB bands and a trailer),
    // the signature, IHDR and IEND, and 64 KiB for ancillary chunks a server may add.
    const std::size_t raw = h * (1 + 3 * w);
    const std::size_t deflated = raw + (raw + 7) / 8 + (raw + 63) / 64 + 5 + 6;
    const std::size_t chunks = 12 * (raw / 8192 + 2) + 8 + 25 + 12;
    return deflated + chunks + 64 * 1024;
}

std::optional<std::string> check_tile_header(ImageFormat format, std::string_view bytes, int width,
                                             int height) {
    const std::string wanted = size_text(width, height);
    if (format == ImageFormat::png) {
        // The signature, then IHDR first (as PNG requires): length 13, type, width, height.
        static constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";
        if (bytes.size() < 8 + 8 + 13 || std::memcmp(bytes.data(), kSignature, 8) != 0 ||
            get_u32(bytes, 8) != 13 || bytes.substr(12, 4) != "IHDR") {
            return "not a PNG file (no signature and IHDR)";
        }
        const std::uint32_t w = get_u32(bytes, 16), h = get_u32(bytes, 20);
        if (w != static_cast<std::uint32_t>(width) || h != static_cast<std::uint32_t>(height)) {
            return "a PNG of " + size_text(w, h) + " pixels, not the " + wanted + " asked for";
        }
        return std::nullopt;
    }
    // PFM: "PF", whitespace, width, whitespace, height, whitespace (decode_pfm reads the rest).
    std::size_t i = 0;
    auto token = [&] {
        while (i < bytes.size() && is_space(bytes[i]))
            ++i;
        const std::size_t start = i;
        while (i < bytes.size() && !is_space(bytes[i]) && i - start < 64)
            ++i;
        return bytes.substr(start, i - start);
    };
    if (token() != "PF") return std::string("not an RGB PFM file (no \"PF\")");
    long long size[2] = {0, 0};
    for (long long& s : size) {
        const std::string_view t = token();
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), s);
        if (t.empty() || ec != std::errc() || end != t.data() + t.size()) {
            return std::string("a PFM header without its size");
        }
    }
    if (size[0] != width || size[1] != height) {
        return "a PFM of " + size_text(size[0], size[1]) + " pixels, not the " + wanted +
               " asked for";
    }
    return std::nullopt;
}

}  // namespace tessera::client
