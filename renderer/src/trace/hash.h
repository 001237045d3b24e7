// Stateless hashing: every random number of a render is a pure function of (seed, pixel,
// sample index, dimension), so a pixel comes out the same whoever renders it, and when.
#pragma once

#include <cstdint>

namespace tessera::detail {

// The splitmix64 finaliser: a bijection on 64-bit words with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

// Combines a key with one more value; order matters (hash(a, b) != hash(b, a)).
constexpr std::uint64_t hash(std::uint64_t key, std::uint64_t value) {
    return mix64(key ^ mix64(value + 0x9e3779b97f4a7c15ull));
}

template <class... Rest>
constexpr std::uint64_t hash(std::uint64_t key, std::uint64_t value, Rest... rest) {
    return hash(hash(key, value), static_cast<std::uint64_t>(rest)...);
}

// Element i of the stream named by `key`: one finaliser per element (splitmix64's own
// construction), where hash(key, i) would take two; for the many values of one pattern.
constexpr std::uint64_t stream(std::uint64_t key, std::uint64_t i) {
    return mix64(key + (i + 1) * 0x9e3779b97f4a7c15ull);
}

// A uniform double in [0, 1) from the top 53 bits of a hash.
constexpr double to_unit(std::uint64_t h) {
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace tessera::detail
