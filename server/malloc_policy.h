// How glibc's malloc keeps and gives back memory in the server process (main() and the
// in-process bench call it first, before any thread starts).
#pragma once

namespace tessera::server {

// At most 4 arenas: glibc gives threads up to 8 a core, each keeping its own freed pages, and
// with a hundred HTTP workers resident memory crept up with every request that landed on a
// worker new to it (bench/soak.py measures it).
// Freed memory at an arena's top kept up to 8 MiB: by default glibc gives back every 128 KiB
// freed there at once, and each give-back is a madvise whose TLB flush interrupts every core;
// a 32x32 render paid three of them and the page faults of taking the memory back (0.09 ms,
// docs/architecture.md, "Small requests"). The parse of a large body still gives its memory
// back (malloc_trim).
void set_malloc_policy();

}  // namespace tessera::server
