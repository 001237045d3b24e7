#include "malloc_policy.h"

#include <malloc.h>

namespace tessera::server {

void set_malloc_policy() {
    mallopt(M_ARENA_MAX, 4);
    mallopt(M_TRIM_THRESHOLD, 8 << 20);
}

}  // namespace tessera::server
