#include "stack_trim.h"

#include <pthread.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>

namespace tessera::server {

namespace {

// Room left below the caller's frame: only the pages below the stack pointer are free, so
// this bounds nothing but the faults of the calls that follow (writing the answer).
constexpr std::uintptr_t kMargin = 32 << 10;

}  // namespace

void release_unused_stack() {
    if (getpid() == gettid()) return;  // the main thread's stack grows on demand: left alone
    pthread_attr_t attr;
    if (pthread_getattr_np(pthread_self(), &attr) != 0) return;
    void* base = nullptr;
    std::size_t size = 0;
    const bool known = pthread_attr_getstack(&attr, &base, &size) == 0;
    pthread_attr_destroy(&attr);
    if (!known || base == nullptr) return;
    const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
    const auto low = (reinterpret_cast<std::uintptr_t>(base) + page - 1) & ~(page - 1);
    volatile char marker = 0;
    const auto here = reinterpret_cast<std::uintptr_t>(&marker);
    if (here < low + kMargin + page) return;
    const std::uintptr_t end = (here - kMargin) & ~(page - 1);
    madvise(reinterpret_cast<void*>(low), end - low, MADV_DONTNEED);
}

}  // namespace tessera::server
