// An allocator for the arrays of a World that grow with its triangles (blocks, nodes, the
// build's own records): blocks of at least 4 MiB are mapped on their own and marked for
// transparent huge pages, smaller ones come from operator new.
// Why: page faults were most of a large World's build; a 2 MiB page is one fault for 512
// (docs/architecture.md, "Fast": the build of a World). Without huge pages it works page by page.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace tessera::detail {

// The mapping of `bytes` (a multiple of kHugePage) at an address aligned to kHugePage, so
// that every part of it can be a huge page; throws std::bad_alloc when there is none.
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline void* map_huge(std::size_t bytes) {
    // Over-map by one huge page, then give back the slack before and after the aligned part.
    const std::size_t span = bytes + kHugePage;
    void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto start = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (start + kHugePage - 1) & ~(kHugePage - 1);
    if (aligned > start) munmap(raw, aligned - start);
    const std::uintptr_t tail = start + span - (aligned + bytes);
    if (tail > 0) munmap(reinterpret_cast<void*>(aligned + bytes), tail);
    auto* p = reinterpret_cast<void*>(aligned);
#ifdef MADV_HUGEPAGE
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: it may be refused, and that is fine
#endif
    return p;
}

template <class T>
struct LargeAllocator {
    using value_type = T;
    static constexpr std::size_t kMappedBytes = std::size_t{4} << 20;

    LargeAllocator() = default;
    template <class U>
    LargeAllocator(const LargeAllocator<U>&) {}

    static std::size_t mapped_size(std::size_t n) {
        return (n * sizeof(T) + kHugePage - 1) & ~(kHugePage - 1);
    }
    T* allocate(std::size_t n) {
        if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
        if (n * sizeof(T) >= kMappedBytes) return static_cast<T*>(map_huge(mapped_size(n)));
        return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{alignof(T)}));
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) >= kMappedBytes) {
            munmap(p, mapped_size(n));
        } else {
            ::operator delete (p, std::align_val_t{alignof(T)});
        }
    }
    template <class U>
    bool operator==(const LargeAllocator<U>&) const {
        return true;
    }
};

template <class T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

}  // namespace tessera::detail
