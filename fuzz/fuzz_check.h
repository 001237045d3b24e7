// What a fuzz target asserts about the code it drives. Not assert(): the replay tests run in
// Release builds, where assert() is compiled out, and a property that is not checked there
// is a regression input that cannot fail.
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(condition)                                                          \
    do {                                                                               \
        if (!(condition)) {                                                            \
            std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, \
                         #condition);                                                  \
            std::abort();                                                              \
        }                                                                              \
    } while (false)
