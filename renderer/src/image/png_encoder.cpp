#include "image/png_encoder.h"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <new>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace tessera {

namespace detail {

namespace {

// Rows in bands of about 1 MiB, deflated on threads and joined as one zlib stream; the cut
// depends on the width alone (docs/architecture.md, "PNG in bands").
constexpr std::size_t kBandBytes = std::size_t{1} << 20;

// zlib's run-length strategy, whose bands can be joined (docs/architecture.md, "PNG in
// bands"); with Z_RLE the level only turns compression on: 1 is the level zlib's header names.
constexpr int kLevel = 1;
constexpr std::uint8_t kZlibHeader[2] = {0x78, 0x01};  // deflate, 32 KiB window, fastest

constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};

void put_u32(std::uint8_t* out, std::uint32_t v) {
    out[0] = static_cast<std::uint8_t>(v >> 24);
    out[1] = static_cast<std::uint8_t>(v >> 16);
    out[2] = static_cast<std::uint8_t>(v >> 8);
    out[3] = static_cast<std::uint8_t>(v);
}

// A chunk is built in place: 4 bytes of length, the 4-letter type, the data, then the CRC of
// type and data. begin_chunk reserves the length and writes the type; end_chunk fills both
// ends in.
std::size_t begin_chunk(std::vector<std::uint8_t>& out, const char (&type)[5]) {
    const std::size_t start = out.size();
    out.resize(start + 4);
    out.insert(out.end(), type, type + 4);
    return start;
}

void end_chunk(std::vector<std::uint8_t>& out, std::size_t start) {
    const std::size_t data = out.size() - start - 8;
    if (data > 0x7fffffffu) throw std::length_error("PNG: a chunk over 2^31 - 1 bytes");
    put_u32(&out[start], static_cast<std::uint32_t>(data));
    const uLong crc = crc32_z(0, &out[start + 4], data + 4);
    out.resize(out.size() + 4);
    put_u32(&out[out.size() - 4], static_cast<std::uint32_t>(crc));
}

void append_chunk(std::vector<std::uint8_t>& out, const char (&type)[5], const std::uint8_t* data,
                  std::size_t size) {
    const std::size_t start = begin_chunk(out, type);
    out.insert(out.end(), data, data + size);
    end_chunk(out, start);
}

struct Band {
    std::vector<std::uint8_t> idat;  // the whole IDAT chunk of this band's share of the stream
    uLong adler = 0;                 // of its filtered bytes
    std::size_t filtered_bytes = 0;
    std::exception_ptr error;
};

// What one thread needs to encode bands, kept from band to band: a megabyte buffer and
// zlib's state, allocated fresh for each band, took 1 to 2 ms an image in page faults.
class BandEncoder {
  public:
    BandEncoder() {
        if (deflateInit2(&z_, kLevel, Z_DEFLATED, -MAX_WBITS, 8, Z_RLE) != Z_OK) {
            throw std::bad_alloc();  // zlib fails here only when it cannot allocate
        }
    }
    ~BandEncoder() { deflateEnd(&z_); }
    BandEncoder(const BandEncoder&) = delete;
    BandEncoder& operator=(const BandEncoder&) = delete;

    // Filters rows [y0, y1) with Sub (each byte less the byte one pixel to its left), the
    // filter that gave the smallest files of the five on our renders, and deflates them.
    void encode(Band& band, int width, int y0, int y1, bool first, bool last,
                const PngRowSource& row) {
        const std::size_t stride = static_cast<std::size_t>(width) * 3;
        filtered_.resize((stride + 1) * static_cast<std::size_t>(y1 - y0));
        scratch_.resize(stride);
        std::uint8_t* f = filtered_.data();
        for (int y = y0; y < y1; ++y, f += stride + 1) {
            const std::uint8_t* r = row(y, scratch_.data());
            f[0] = 1;  // Sub
            std::memcpy(f + 1, r, 3);
            for (std::size_t i = 3; i < stride; ++i)
                f[1 + i] = static_cast<std::uint8_t>(r[i] - r[i - 3]);
        }
        band.filtered_bytes = filtered_.size();
        band.adler = adler32_z(adler32_z(0, nullptr, 0), filtered_.data(), filtered_.size());

        const std::size_t start = begin_chunk(band.idat, "IDAT");
        if (first) {
            band.idat.insert(band.idat.end(), std::begin(kZlibHeader), std::end(kZlibHeader));
        }
        deflate_into(band.idat, last);
        end_chunk(band.idat, start);
    }

  private:
    // Appends the raw deflate data of the filtered rows to `out`, ending with a sync flush
    // or, for the last band, the final block.
    void deflate_into(std::vector<std::uint8_t>& out, bool last) {
        if (deflateReset(&z_) != Z_OK) throw std::logic_error("PNG: zlib stream error");
        z_.next_in = filtered_.data();
        z_.avail_in = static_cast<uInt>(filtered_.size());
        const int flush = last ? Z_FINISH : Z_SYNC_FLUSH;
        // The bound holds for Z_FINISH; a sync flush adds its 5-byte marker, and the loop
        // takes more room if ever zlib needs it.
        std::size_t room = deflateBound(&z_, static_cast<uLong>(filtered_.size())) + 16;
        for (;;) {
            const std::size_t start = out.size();
            out.resize(start + room);
            z_.next_out = out.data() + start;
            z_.avail_out = static_cast<uInt>(room);
            const int status = deflate(&z_, flush);
            out.resize(out.size() - z_.avail_out);
            if (status == Z_STREAM_ERROR) throw std::logic_error("PNG: zlib stream error");
            const bool finished = last ? status == Z_STREAM_END : z_.avail_out > 0;
            if (finished) return;
            room = 64 * 1024;
        }
    }

    z_stream z_{};
    std::vector<std::uint8_t> filtered_;
    std::vector<std::uint8_t> scratch_;
};

}  // namespace

std::vector<std::uint8_t> encode_png_rows(int width, int height, const PngRowSource& row,
                                          unsigned threads) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("encode_png: empty image");
    const std::size_t row_bytes = static_cast<std::size_t>(width) * 3 + 1;
    // zlib counts a band's bytes in 32 bits; no image we render comes near.
    if (row_bytes > (std::size_t{1} << 30)) throw std::length_error("encode_png: rows too wide");
    const int rows_per_band = static_cast<int>(
        std::clamp<std::size_t>(kBandBytes / row_bytes, 1, static_cast<std::size_t>(height)));
    const int band_count = (height + rows_per_band - 1) / rows_per_band;
    std::vector<Band> bands(static_cast<std::size_t>(band_count));

    std::atomic<int> next{0};
    auto work = [&] {
        std::optional<BandEncoder> encoder;
        for (int b; (b = next.fetch_add(1)) < band_count;) {
            const int y0 = b * rows_per_band;
            const int y1 = std::min(height, y0 + rows_per_band);
            try {
                if (!encoder) encoder.emplace();
                encoder->encode(bands[b], width, y0, y1, b == 0, b == band_count - 1, row);
            } catch (...) {
                bands[b].error = std::current_exception();
            }
        }
    };
    {
        std::vector<std::jthread> helpers;
        const unsigned wanted = std::min<unsigned>(std::max(threads, 1u), band_count);
        try {
            for (unsigned i = 1; i < wanted; ++i)
                helpers.emplace_back(work);
        } catch (const std::system_error&) {
            // No more threads to be had: the ones started and this one do the rest.
        }
        work();
    }  // the helpers join here
    for (const Band& band : bands) {
        if (band.error) std::rethrow_exception(band.error);
    }

    std::vector<std::uint8_t> png(std::begin(kSignature), std::end(kSignature));
    std::uint8_t header[13] = {};
    put_u32(header, static_cast<std::uint32_t>(width));
    put_u32(header + 4, static_cast<std::uint32_t>(height));
    header[8] = 8;  // bits per channel
    header[9] = 2;  // colour type: RGB
    // compression, filter method and interlace: 0 (deflate, adaptive filters, none)
    append_chunk(png, "IHDR", header, sizeof header);
    uLong adler = bands[0].adler;
    for (std::size_t b = 0; b < bands.size(); ++b) {
        png.insert(png.end(), bands[b].idat.begin(), bands[b].idat.end());
        if (b > 0) {
            adler = adler32_combine(adler, bands[b].adler,
                                    static_cast<z_off_t>(bands[b].filtered_bytes));
        }
    }
    // The stream's Adler-32 trailer, known only when every band is done: an IDAT of its own.
    std::uint8_t trailer[4];
    put_u32(trailer, static_cast<std::uint32_t>(adler));
    append_chunk(png, "IDAT", trailer, sizeof trailer);
    append_chunk(png, "IEND", nullptr, 0);
    return png;
}

}  // namespace detail

}  // namespace tessera
