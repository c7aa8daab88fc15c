// Morton (Z-order) keys: the bits of the D integer coordinates interleaved, so that a contiguous
// range of keys is a compact piece of space (Warren & Salmon 1993, Supercomputing '93, 12). The
// domain decomposition cuts the key line into one range per process. Needs no MPI.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>

#include "solver/core/vec.hpp"

namespace aprsph {

// Bits per axis: 63 in 1D, 31 in 2D, 21 in 3D (a key fits in 63 bits).
template <int D>
constexpr int kMortonBitsPerAxis = 63 / D;
template <int D>
constexpr int kMortonBits = D * kMortonBitsPerAxis<D>;

namespace detail {
// The low bits of c spread out with D - 1 zero bits between them ("magic numbers" bit spreading:
// each line moves half of the remaining groups into place).
template <int D>
inline std::uint64_t spread_bits(std::uint64_t c) {
  if constexpr (D == 1) {
    return c;
  } else if constexpr (D == 2) {
    c &= 0x7fffffffull;
    c = (c | (c << 16)) & 0x0000ffff0000ffffull;
    c = (c | (c << 8)) & 0x00ff00ff00ff00ffull;
    c = (c | (c << 4)) & 0x0f0f0f0f0f0f0f0full;
    c = (c | (c << 2)) & 0x3333333333333333ull;
    return (c | (c << 1)) & 0x5555555555555555ull;
  } else {
    c &= 0x1fffffull;
    c = (c | (c << 32)) & 0x001f00000000ffffull;
    c = (c | (c << 16)) & 0x001f0000ff0000ffull;
    c = (c | (c << 8)) & 0x100f00f00f00f00full;
    c = (c | (c << 4)) & 0x10c30c30c30c30c3ull;
    return (c | (c << 2)) & 0x1249249249249249ull;
  }
}
}  // namespace detail

// The key of x in the box [lo, hi): positions outside it (an open axis) are clamped to its faces.
// Within each group of D bits, axis 0 is the most significant.
template <int D>
std::uint64_t morton_key(const Vec<D>& x, const Vec<D>& lo, const Vec<D>& hi) {
  constexpr int bits = kMortonBitsPerAxis<D>;
  const double cells = static_cast<double>(std::uint64_t{1} << bits);
  std::uint64_t key = 0;
  for (int k = 0; k < D; ++k) {
    const double t = (x[k] - lo[k]) / (hi[k] - lo[k]) * cells;
    const std::uint64_t c = t <= 0.0 ? 0 : static_cast<std::uint64_t>(std::min(t, cells - 1.0));
    key |= detail::spread_bits<D>(c) << (D - 1 - k);
  }
  return key;
}

// The decomposition's histogram bins: the key's leading bits (5 per axis in 3D, 16 in all in 1D and
// 2D), so that a cut is found from one reduction of 2^15-2^16 counts.
template <int D>
constexpr int kMortonBinBits = D == 3 ? 15 : 16;
template <int D>
inline std::uint32_t morton_bin(std::uint64_t key) {
  return static_cast<std::uint32_t>(key >> (kMortonBits<D> - kMortonBinBits<D>));
}

}  // namespace aprsph
