#include "image/png_encoder.h"

#include <zlib.h>

#include <climits>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <utility>

#include "image/png_deflate.h"
#include "tessera/huge_pages.h"

namespace tessera::detail {
namespace {

// What stb_image_write's compress hook needs and cannot be passed: the thread count, and
// the exception it must not let through stb's C frames (which would leak stb's buffers).
thread_local unsigned t_threads = 1;
thread_local std::size_t t_row_bytes = 0;
thread_local std::exception_ptr t_error;

// stb's hook: the zlib stream of its filtered rows, in a block stb frees with free().
unsigned char* compress_for_stb(unsigned char* data, int size, int* out_size, int /*quality*/) {
    try {
        const std::vector<std::uint8_t> stream =
            deflate_in_bands(data, static_cast<std::size_t>(size), t_row_bytes, t_threads);
        if (stream.size() > static_cast<std::size_t>(INT_MAX))
            throw std::length_error("PNG: too large");
        auto* out = static_cast<unsigned char*>(std::malloc(stream.size()));
        if (out == nullptr) throw std::bad_alloc();
        std::memcpy(out, stream.data(), stream.size());
        *out_size = static_cast<int>(stream.size());
        return out;
    } catch (...) {
        t_error = std::current_exception();
        return nullptr;
    }
}

// stb's buffers, its filtered rows the largest (the image's size again): a fresh block of
// megabytes faulted in 4 KiB pages cost more than deflating it, so large ones are advised
// into huge pages first (tessera/huge_pages.h, which leaves blocks of under two alone).
void* malloc_for_stb(std::size_t size) {
    void* p = std::malloc(size);
    if (p != nullptr) advise_huge_pages(p, size);
    return p;
}

unsigned int crc_for_stb(const unsigned char* data, int size) {
    return static_cast<unsigned int>(crc32_z(0, data, static_cast<std::size_t>(size)));
}

}  // namespace
}  // namespace tessera::detail

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#define STBI_WRITE_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_ZLIB_COMPRESS tessera::detail::compress_for_stb
#define STBIW_CRC32 tessera::detail::crc_for_stb
#define STBIW_MALLOC(size) tessera::detail::malloc_for_stb(size)
#define STBIW_REALLOC(p, size) std::realloc(p, size)
#define STBIW_FREE(p) std::free(p)
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace tessera::detail {
namespace {

// Sub (each byte less the byte one pixel to its left) on every row: the filter that gave the
// smallest files of the five on our renders, and a fixed one keeps the bytes simple to
// reason about. Set once, before main, so that no render writes stb's global.
const bool kSubFilter = (stbi_write_force_png_filter = 1, true);

}  // namespace

std::vector<std::uint8_t> encode_png_rgb(const std::uint8_t* rgb, int width, int height,
                                         unsigned threads) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("encode_png: empty image");
    const std::size_t row_bytes = static_cast<std::size_t>(width) * 3 + 1;
    // stb counts in int: the filtered rows must fit.
    if (row_bytes * static_cast<std::size_t>(height) > static_cast<std::size_t>(INT_MAX) / 2) {
        throw std::length_error("encode_png: image too large for one PNG");
    }
    (void)kSubFilter;
    t_threads = threads;
    t_row_bytes = row_bytes;
    t_error = nullptr;
    int size = 0;
    unsigned char* png = stbi_write_png_to_mem(rgb, width * 3, width, height, 3, &size);
    if (png == nullptr) {
        if (t_error) std::rethrow_exception(std::exchange(t_error, nullptr));
        throw std::bad_alloc();  // stb fails otherwise only when malloc does
    }
    std::vector<std::uint8_t> bytes(png, png + size);
    STBIW_FREE(png);
    return bytes;
}

}  // namespace tessera::detail
