#include "tessera/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace tessera {

void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
    if (bytes < 2 * kHugePageBytes) return;
    const auto start = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t first = (start + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
    const std::uintptr_t last = (start + bytes) & ~(kHugePageBytes - 1);
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

void reserve_huge(std::string& text, std::size_t n) {
    if (n <= text.capacity()) return;
    std::string bigger;
    bigger.reserve(n);
    advise_huge_pages(bigger.data(), bigger.capacity());
    bigger.append(text);
    text.swap(bigger);
}

}  // namespace tessera
