// The zlib stream of a PNG's filtered rows, deflated in bands on threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tessera::detail {

// The zlib stream (header, deflate data, Adler-32) of `size` bytes of filtered PNG rows, each
// `row_bytes` long (its filter byte included), on up to `threads` threads. The rows are cut
// into bands of about 1 MiB by `row_bytes` alone, so the bytes never depend on `threads`.
// Throws std::bad_alloc when memory runs out, std::length_error past zlib's 32-bit counts.
std::vector<std::uint8_t> deflate_in_bands(const std::uint8_t* filtered, std::size_t size,
                                           std::size_t row_bytes, unsigned threads);

}  // namespace tessera::detail
