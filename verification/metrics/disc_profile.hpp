// Radial profiles of a disc: surface density and scale height in annuli about a centre (the
// cylindrical radius in the x-y plane), for the disc setup's tests and the Keplerian catalogue.
#pragma once
#include <cmath>
#include <vector>

#include "solver/particles/particle_set.hpp"

namespace aprsph::verification {

struct DiscProfile {
  std::vector<double> r;      // bin centres (geometric mean of the edges)
  std::vector<double> sigma;  // mass in the annulus / its area
  std::vector<double> h_rms;  // mass-weighted rms of z about the midplane (3D; 0 in 2D)
  std::vector<long> count;
};

// Profiles in annuli with the given edges (ascending).
template <int D>
DiscProfile disc_profile(const ParticleSet<D>& p, const std::vector<double>& edges, const Vec<D>& centre = Vec<D>::Zero()) {
  const std::size_t nb = edges.size() - 1;
  DiscProfile out;
  out.r.resize(nb);
  out.sigma.assign(nb, 0.0);
  out.h_rms.assign(nb, 0.0);
  out.count.assign(nb, 0);
  std::vector<double> mz2(nb, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec<D> d = p.pos[i] - centre;
    const double R = std::hypot(d[0], d[1]);
    if (R < edges.front() || R >= edges.back()) continue;
    std::size_t lo = 0, hi = edges.size() - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (edges[mid] <= R ? lo : hi) = mid;
    }
    out.sigma[lo] += p.mass[i];
    if constexpr (D == 3) mz2[lo] += p.mass[i] * d[2] * d[2];
    out.count[lo] += 1;
  }
  for (std::size_t b = 0; b < nb; ++b) {
    out.r[b] = std::sqrt(edges[b] * edges[b + 1]);
    if (out.sigma[b] > 0.0) out.h_rms[b] = std::sqrt(mz2[b] / out.sigma[b]);
    out.sigma[b] /= M_PI * (edges[b + 1] * edges[b + 1] - edges[b] * edges[b]);
  }
  return out;
}

// n + 1 logarithmically spaced edges from r0 to r1.
inline std::vector<double> log_edges(double r0, double r1, int n) {
  std::vector<double> e(n + 1);
  for (int k = 0; k <= n; ++k) e[k] = r0 * std::pow(r1 / r0, static_cast<double>(k) / n);
  return e;
}

}  // namespace aprsph::verification
