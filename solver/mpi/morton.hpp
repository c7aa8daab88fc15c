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

// The key of x in the box [lo, hi): positions outside it (an open axis) are clamped to its faces.
template <int D>
std::uint64_t morton_key(const Vec<D>& x, const Vec<D>& lo, const Vec<D>& hi) {
  constexpr int bits = kMortonBitsPerAxis<D>;
  const double cells = static_cast<double>(std::uint64_t{1} << bits);
  std::array<std::uint64_t, D> c{};
  for (int k = 0; k < D; ++k) {
    const double t = (x[k] - lo[k]) / (hi[k] - lo[k]) * cells;
    c[k] = t <= 0.0 ? 0 : static_cast<std::uint64_t>(std::min(t, cells - 1.0));
  }
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int k = 0; k < D; ++k) key = (key << 1) | ((c[k] >> b) & 1u);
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
