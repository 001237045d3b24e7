// tessera/huge_pages.h for the arrays a parse fills (a mesh's positions and triangles).
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "tessera/huge_pages.h"

namespace tessera::detail {

// Capacity for at least `n` elements, a new buffer advised before the old elements move in.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
    if (n <= v.capacity()) return;
    std::vector<T> bigger;
    bigger.reserve(n);
    advise_huge_pages(bigger.data(), bigger.capacity() * sizeof(T));
    bigger.insert(bigger.end(), v.begin(), v.end());
    v.swap(bigger);
}

// push_back, growing by doubling into advised buffers.
template <class T>
void push_back_huge(std::vector<T>& v, const T& value) {
    if (v.size() == v.capacity()) reserve_huge(v, std::max<std::size_t>(16, 2 * v.capacity()));
    v.push_back(value);
}

// `s` resized to `n` characters (their values unspecified but set), advised first.
inline void resize_huge(std::string& s, std::size_t n) {
    tessera::reserve_huge(s, n);
    s.resize(n);
}

}  // namespace tessera::detail
