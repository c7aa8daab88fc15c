// The simulation domain: bounds and periodicity per axis, with minimum-image separations.
#pragma once
#include <array>
#include <cmath>

#include "solver/core/vec.hpp"

namespace aprsph {

template <int D>
struct Box {
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();
  std::array<bool, D> periodic{};
  // Test-only (InjectedDefects::wrap_x_length, set by the harness): wrap() shifts by the x length on
  // every axis, a copy-and-paste slip that only a non-cubic box with motion across its y or z
  // edges shows.
  bool defect_wrap_x_length = false;

  double length(int k) const { return hi[k] - lo[k]; }

  // Separation a - b, wrapped to the nearest periodic image on periodic axes.
  Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const {
    Vec<D> d = a - b;
    for (int k = 0; k < D; ++k) {
      if (periodic[k]) {
        const double L = length(k);
        if (d[k] > 0.5 * L) d[k] -= L;
        else if (d[k] < -0.5 * L) d[k] += L;
      }
    }
    return d;
  }

  // Map a position back into the box on periodic axes (no-op on open axes).
  void wrap(Vec<D>& x) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic[k]) continue;
      const double L = length(defect_wrap_x_length ? 0 : k);
      if (x[k] < lo[k]) x[k] += L * std::ceil((lo[k] - x[k]) / L);
      if (x[k] >= hi[k]) x[k] -= L * std::floor((x[k] - lo[k]) / L);
      if (x[k] >= hi[k] || x[k] < lo[k]) x[k] = lo[k];  // guard against round-off at the edge
    }
  }

  // Smallest periodic length: a search radius must stay below half of it.
  double min_periodic_length() const {
    double m = INFINITY;
    for (int k = 0; k < D; ++k)
      if (periodic[k]) m = std::min(m, length(k));
    return m;
  }
};

}  // namespace aprsph
