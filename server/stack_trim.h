// cpp-httplib 0.11.4 parses a Range header with std::regex, whose matcher recurses once per
// character: an 8 KB header touches about 4 MB of the worker thread's stack, and those pages
// stay resident for the thread's life (a hundred workers: 400 MB), though the request is then
// refused. This gives them back.
#pragma once

#include <cstddef>

namespace tessera::server {

// Returns the pages of this thread's stack below the current frame (less a margin for the
// calls that follow) to the system; they read as zero when touched again. Does nothing on the
// process's main thread or where the stack's bounds cannot be known.
void release_unused_stack();

// Headers longer than this may have cost a deep parse (see above).
inline constexpr std::size_t kDeepParseBytes = 512;

}  // namespace tessera::server
