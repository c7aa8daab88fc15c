// Global conserved totals (mass, momentum, angular momentum, energies), summed in a fixed order
// so the same particles give the same bits whatever the thread count, with compensated sums so a
// drift of 1e-12 over 1e5 particles is physics, not summation error (a plain sum is good to N ulp).
#pragma once
#include <array>
#include <cmath>

#include "solver/core/compensated_sum.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

struct Conserved {
  double mass = 0.0;
  std::array<double, 3> momentum{};
  std::array<double, 3> angular_momentum{};  // about the origin; z only in 2D, zero in 1D
  double kinetic = 0.0;
  double thermal = 0.0;
  double momentum_scale = 0.0;  // sum m |v|: the scale against which momentum errors are relative
  double angular_scale = 0.0;   // sum m |x||v|
  double total_energy() const { return kinetic + thermal; }
  double energy() const { return total_energy(); }
};

template <int D>
Conserved conserved_totals(const ParticleSet<D>& p) {
  CompensatedSum mass, px[3], lx[3], kinetic, thermal, pscale, lscale;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = p.mass[i];
    const auto& x = p.pos[i];
    const auto& v = p.vel[i];
    mass.add(m);
    for (int k = 0; k < D; ++k) px[k].add(m * v[k]);
    if constexpr (D == 2) {
      lx[2].add(m * (x[0] * v[1] - x[1] * v[0]));
    } else if constexpr (D == 3) {
      lx[0].add(m * (x[1] * v[2] - x[2] * v[1]));
      lx[1].add(m * (x[2] * v[0] - x[0] * v[2]));
      lx[2].add(m * (x[0] * v[1] - x[1] * v[0]));
    }
    kinetic.add(0.5 * m * v.squaredNorm());
    thermal.add(m * p.u[i]);
    pscale.add(m * v.norm());
    lscale.add(m * x.norm() * v.norm());
  }
  Conserved c;
  c.mass = mass.value();
  for (int k = 0; k < 3; ++k) {
    c.momentum[k] = px[k].value();
    c.angular_momentum[k] = lx[k].value();
  }
  c.kinetic = kinetic.value();
  c.thermal = thermal.value();
  c.momentum_scale = pscale.value();
  c.angular_scale = lscale.value();
  return c;
}

}  // namespace aprsph
