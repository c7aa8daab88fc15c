// Right- and left-going parts of a linear acoustic wave along x. For the linearised Euler
// equations in 1D the Riemann invariants of small perturbations about (rho0, v = 0) are
// R = (drho/rho0 + dv/c) / 2, travelling at +c, and L = (drho/rho0 - dv/c) / 2, travelling at -c
// (e.g. LeVeque 2002, Finite Volume Methods, sec. 3.1-3.2: the eigen-decomposition of the
// acoustics system). A wave sent rightwards has L = 0; whatever L a scheme shows is reflected (or
// spurious) sound. Each part is binned along x and its Fourier mode taken with binned_mode.
#pragma once
#include <vector>

#include "verification/metrics/fourier.hpp"

namespace aprsph::verification {

struct WaveSplit {
  FourierMode right, left;  // mode of R and of L, amplitude in units of drho/rho0
};

// x: positions along the wave; drho: drho/rho0; dv: dv/c per sample (particle).
inline WaveSplit split_waves(const std::vector<double>& x, const std::vector<double>& drho,
                             const std::vector<double>& dv, double lo, double length, int nbins, int mode) {
  std::vector<double> r(x.size()), l(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    r[i] = 0.5 * (drho[i] + dv[i]);
    l[i] = 0.5 * (drho[i] - dv[i]);
  }
  return {binned_mode(x, r, lo, length, nbins, mode), binned_mode(x, l, lo, length, nbins, mode)};
}

}  // namespace aprsph::verification
