#include "image/png_deflate.h"

#include <zlib.h>

#include <algorithm>
#include <memory>
#include <new>
#include <stdexcept>

#include "image/bands.h"

namespace tessera::detail {

namespace {

// Rows in bands of about 1 MiB, deflated on threads and joined as one zlib stream; the cut
// depends on the row length alone (docs/architecture.md, "PNG in bands").
constexpr std::size_t kBandBytes = std::size_t{1} << 20;

// zlib's run-length strategy, whose bands can be joined (docs/architecture.md, "PNG in
// bands"); with Z_RLE the level only turns compression on: 1 is the level zlib's header names.
constexpr int kLevel = 1;
constexpr std::uint8_t kZlibHeader[2] = {0x78, 0x01};  // deflate, 32 KiB window, fastest

// One band's raw deflate data, ending with a sync flush or, for the last band, the final
// block; and the Adler-32 of its input.
struct Band {
    std::vector<std::uint8_t> deflated;
    uLong adler = 0;
    std::size_t bytes = 0;
};

// zlib's state, kept from band to band by the thread that owns it: allocated fresh for each
// band, it took 1 to 2 ms an image in page faults.
class BandDeflater {
  public:
    BandDeflater() {
        if (deflateInit2(&z_, kLevel, Z_DEFLATED, -MAX_WBITS, 8, Z_RLE) != Z_OK) {
            throw std::bad_alloc();  // zlib fails here only when it cannot allocate
        }
    }
    ~BandDeflater() { deflateEnd(&z_); }
    BandDeflater(const BandDeflater&) = delete;
    BandDeflater& operator=(const BandDeflater&) = delete;

    void deflate_band(Band& band, const std::uint8_t* in, std::size_t size, bool last) {
        band.bytes = size;
        band.adler = adler32_z(adler32_z(0, nullptr, 0), in, size);
        if (deflateReset(&z_) != Z_OK) throw std::logic_error("PNG: zlib stream error");
        z_.next_in = const_cast<std::uint8_t*>(in);  // zlib's API is not const, it only reads
        z_.avail_in = static_cast<uInt>(size);
        const int flush = last ? Z_FINISH : Z_SYNC_FLUSH;
        // Into the thread's scratch buffer, then copied out at its size: a band's stream is
        // a small part of its bound, and a vector sized to the bound was zeroed whole (6 MB
        // at 1080p, page faults included, a sixth of a fresh process's encoding). The bound
        // holds for Z_FINISH; a sync flush adds its 5-byte marker, and the loop takes more
        // room if ever zlib needs it. zlib's output does not depend on how its room is given.
        const std::size_t bound = deflateBound(&z_, static_cast<uLong>(size)) + 16;
        if (scratch_bytes_ < bound) {
            scratch_.reset(new std::uint8_t[bound]);  // not zeroed: only what zlib writes is read
            scratch_bytes_ = bound;
        }
        band.deflated.clear();
        for (;;) {
            z_.next_out = scratch_.get();
            z_.avail_out = static_cast<uInt>(scratch_bytes_);
            const int status = deflate(&z_, flush);
            if (status == Z_STREAM_ERROR) throw std::logic_error("PNG: zlib stream error");
            band.deflated.insert(band.deflated.end(), scratch_.get(), z_.next_out);
            const bool finished = last ? status == Z_STREAM_END : z_.avail_out > 0;
            if (finished) return;
        }
    }

  private:
    z_stream z_{};
    std::unique_ptr<std::uint8_t[]> scratch_;
    std::size_t scratch_bytes_ = 0;
};

}  // namespace

std::vector<std::uint8_t> deflate_in_bands(const std::uint8_t* filtered, std::size_t size,
                                           std::size_t row_bytes, unsigned threads) {
    // zlib counts a band's bytes in 32 bits; no image we render comes near.
    if (row_bytes == 0 || row_bytes > (std::size_t{1} << 30)) {
        throw std::length_error("PNG: rows too wide to deflate");
    }
    const std::size_t rows = size / row_bytes;
    const std::size_t rows_per_band =
        std::clamp<std::size_t>(kBandBytes / row_bytes, 1, std::max<std::size_t>(rows, 1));
    const std::size_t band_bytes = rows_per_band * row_bytes;
    const int band_count =
        static_cast<int>(std::max<std::size_t>((size + band_bytes - 1) / band_bytes, 1));
    std::vector<Band> bands(static_cast<std::size_t>(band_count));

    run_in_bands<BandDeflater>(band_count, threads, [&](BandDeflater& deflater, int b) {
        const std::size_t at = static_cast<std::size_t>(b) * band_bytes;
        deflater.deflate_band(bands[static_cast<std::size_t>(b)], filtered + at,
                              std::min(band_bytes, size - at), b == band_count - 1);
    });

    std::size_t total = sizeof kZlibHeader + 4;
    for (const Band& band : bands)
        total += band.deflated.size();
    std::vector<std::uint8_t> stream(std::begin(kZlibHeader), std::end(kZlibHeader));
    stream.reserve(total);
    uLong adler = bands[0].adler;
    for (std::size_t b = 0; b < bands.size(); ++b) {
        stream.insert(stream.end(), bands[b].deflated.begin(), bands[b].deflated.end());
        if (b > 0)
            adler = adler32_combine(adler, bands[b].adler, static_cast<z_off_t>(bands[b].bytes));
    }
    for (int shift = 24; shift >= 0; shift -= 8)
        stream.push_back(static_cast<std::uint8_t>(adler >> shift));
    return stream;
}

}  // namespace tessera::detail
