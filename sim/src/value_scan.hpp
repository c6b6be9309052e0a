// The scan that checks scenario values (files and in-memory arrays alike) before any simulation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace nadir::sim::detail {

/// Index of the first of the n values at v that is not finite or exceeds `bound` in magnitude, or
/// n when all are good. One branch-free pass per chunk (vectorisable); only a chunk holding a bad
/// value is searched again.
inline std::size_t first_bad_value(const double* v, std::size_t n, double bound) {
  constexpr std::size_t kChunk = 2048;
  for (std::size_t a = 0; a < n; a += kChunk) {
    const std::size_t e = std::min(n, a + kChunk);
    bool bad = false;
    for (std::size_t i = a; i < e; ++i) bad |= !(std::fabs(v[i]) <= bound);  // NaN: !(NaN <= b)
    if (bad)
      for (std::size_t i = a; i < e; ++i)
        if (!(std::fabs(v[i]) <= bound)) return i;
  }
  return n;
}

}  // namespace nadir::sim::detail
