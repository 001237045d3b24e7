// Work cut into numbered bands, run on a few threads: the PNG's conversion and its deflate.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <optional>
#include <system_error>
#include <thread>
#include <vector>

namespace tessera::detail {

// Calls work(state, band) for every band in [0, count), on up to `threads` threads (this one
// included), each band once; `state` is a State of the thread's own, made when it takes its
// first band (zlib's state, say, kept from band to band). Rethrows the first band's
// exception, if any, once all are done.
template <class State, class Work>
void run_in_bands(int count, unsigned threads, Work&& work) {
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(std::max(count, 0)));
    std::atomic<int> next{0};
    auto take = [&] {
        std::optional<State> state;
        for (int b; (b = next.fetch_add(1)) < count;) {
            try {
                if (!state) state.emplace();
                work(*state, b);
            } catch (...) {
                errors[static_cast<std::size_t>(b)] = std::current_exception();
            }
        }
    };
    {
        std::vector<std::jthread> helpers;
        const unsigned wanted =
            std::min<unsigned>(std::max(threads, 1u), static_cast<unsigned>(std::max(count, 1)));
        try {
            for (unsigned i = 1; i < wanted; ++i)
                helpers.emplace_back(take);
        } catch (const std::system_error&) {
            // No more threads to be had: the ones started and this one do the rest.
        }
        take();
    }  // the helpers join here
    for (const auto& error : errors) {
        if (error) std::rethrow_exception(error);
    }
}

}  // namespace tessera::detail
