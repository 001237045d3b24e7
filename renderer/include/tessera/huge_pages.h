// Huge pages for the large buffers a scene's reading fills once (its text, a mesh's arrays).
// Fresh memory costs a page fault per 4 KiB page, which on this project's VM made up most of
// reading a big mesh (37 MB of text faulted in: 90 ms, against 10 ms in 2 MiB pages).
#pragma once

#include <cstddef>
#include <string>

namespace tessera {

// The huge page of x86-64 Linux (transparent huge pages).
inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes), which are not read
// (memory fresh from malloc may be given); only memory not yet touched gains. Advice only: the
// kernel may refuse it, and nothing changes but speed.
void advise_huge_pages(void* data, std::size_t bytes);

// Capacity for at least `n` characters, a new buffer advised before the old ones move in.
void reserve_huge(std::string& text, std::size_t n);

}  // namespace tessera
