// Text that came from a server, made safe to print: a hostile server must not be able to move
// the cursor, rewrite the screen or set the window title of the terminal it is printed on.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace tessera::client {

// `text` with every control character (C0, DEL, C1, the Unicode bidirectional overrides and
// isolates) written as \xNN or \uNNNN and every byte that is not UTF-8 as \xNN, so that an
// ANSI escape sequence prints as visible text. Longer than `max_bytes`: cut there (at a
// character's start) and ended with "...".
std::string escape_for_terminal(std::string_view text, std::size_t max_bytes = 1000);

}  // namespace tessera::client
