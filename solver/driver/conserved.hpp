// Global conserved totals (mass, momentum, angular momentum, energies) of the gas and the point
// masses (their orbital and spin angular momentum, kinetic and potential energy), summed in a fixed order
// so the same particles give the same bits whatever the thread count, with compensated sums so a
// drift of 1e-12 over 1e5 particles is physics, not summation error (a plain sum is good to N ulp).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "solver/core/compensated_sum.hpp"
#include "solver/particles/particle_set.hpp"
#include "solver/particles/point_mass_set.hpp"
#include "solver/physics/point_mass_gravity.hpp"

namespace aprsph {

struct Conserved {
  double mass = 0.0;
  std::array<double, 3> momentum{};
  std::array<double, 3> angular_momentum{};  // about the origin; z only in 2D, zero in 1D
  double kinetic = 0.0;
  double thermal = 0.0;
  double potential = 0.0;       // gravitational, of gas and point masses (0 without them)
  double momentum_scale = 0.0;  // sum m |v|: the scale against which momentum errors are relative
  double angular_scale = 0.0;   // sum m |x||v|
  double total_energy() const { return kinetic + thermal + potential; }
  double energy() const { return total_energy(); }
};

namespace detail {

// Adds one body's mass, momentum, orbital angular momentum about the origin and kinetic energy.
template <int D>
struct Totals {
  CompensatedSum mass, px[3], lx[3], kinetic, thermal, pscale, lscale;
  void add_body(double m, const Vec<D>& x, const Vec<D>& v) {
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
    pscale.add(m * v.norm());
    lscale.add(m * x.norm() * v.norm());
  }
  Conserved value() const {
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
  // Adds another set of sums (both parts of each, so the compensation carries over).
  void merge(const Totals& o) {
    auto both = [](CompensatedSum& a, const CompensatedSum& b) {
      a.add(b.s);
      a.add(b.c);
    };
    both(mass, o.mass);
    for (int k = 0; k < 3; ++k) {
      both(px[k], o.px[k]);
      both(lx[k], o.lx[k]);
    }
    both(kinetic, o.kinetic);
    both(thermal, o.thermal);
    both(pscale, o.pscale);
    both(lscale, o.lscale);
  }
  // Every sum in a fixed order (the exchange of sums between processes).
  template <class F>
  void for_each_sum(F&& f) {
    f(mass);
    for (int k = 0; k < 3; ++k) f(px[k]);
    for (int k = 0; k < 3; ++k) f(lx[k]);
    f(kinetic);
    f(thermal);
    f(pscale);
    f(lscale);
  }
};

// The gas's sums in blocks of a fixed number of particles, whatever the thread count, each block's
// sums then merged in block order: the same bits with any number of threads. In parallel because
// the APR update takes these totals twice (10^6 particles: 11.7 ms each on one thread, 6.2 ms
// on two, of the update's 61 ms).
template <int D>
Totals<D> gas_totals(const ParticleSet<D>& p) {
  constexpr std::ptrdiff_t kBlock = 16384;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size()), blocks = (n + kBlock - 1) / kBlock;
  std::vector<Totals<D>> part(static_cast<std::size_t>(blocks));
  const double *mass = p.mass.data(), *u = p.u.data();
  const Vec<D>*pos = p.pos.data(), *vel = p.vel.data();
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (std::ptrdiff_t b = 0; b < blocks; ++b) {
    Totals<D> t;  // a local, which the compiler keeps in registers
    const std::ptrdiff_t end = std::min(n, (b + 1) * kBlock);
    for (std::ptrdiff_t i = b * kBlock; i < end; ++i) {
      t.add_body(mass[i], pos[i], vel[i]);
      t.thermal.add(mass[i] * u[i]);
    }
    part[static_cast<std::size_t>(b)] = t;
  }
  Totals<D> t;
  for (const auto& q : part) t.merge(q);
  return t;
}

}  // namespace detail

template <int D>
Conserved conserved_totals(const ParticleSet<D>& p) {
  return detail::gas_totals(p).value();
}

// Gas and point masses together: their spins count in the angular momentum, the potential energy
// of both in the energy. A fixed point mass is an external potential (its mass counts, it has no
// momentum); with one, only the angular momentum about it is conserved.
template <int D>
Conserved conserved_totals(const ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g) {
  detail::Totals<D> t = detail::gas_totals(p);
  for (std::size_t k = 0; k < pm.size(); ++k) {
    t.add_body(pm.mass[k], pm.pos[k], pm.vel[k]);
    if constexpr (D >= 2) {
      for (int a = (D == 2 ? 2 : 0); a < 3; ++a) t.lx[a].add(pm.spin[k][a]);
    }
  }
  Conserved c = t.value();
  if (!pm.empty()) c.potential = point_mass_potential_energy(p, pm, g);
  return c;
}

// The totals of a particle set spread over processes, each holding its share of the gas and every
// point mass (Domain<D>): each process's compensated sums (and its gas's potential energy in the
// point masses' field) are exchanged with `gather_everywhere` (each process's vector concatenated
// in rank order) and merged in rank order, so every process gets the same bits; the point masses
// are added once. Across process counts the totals agree to the sums' round-off, not bit for bit.
template <int D, class GatherEverywhere>
Conserved conserved_totals_shared(const ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g,
                                  GatherEverywhere&& gather_everywhere) {
  detail::Totals<D> mine = detail::gas_totals(p);
  CompensatedSum potential;
  if (!pm.empty()) add_gas_potential_energy(p, pm, g, potential);
  std::vector<double> flat;
  mine.for_each_sum([&](CompensatedSum& s) { flat.insert(flat.end(), {s.s, s.c}); });
  flat.insert(flat.end(), {potential.s, potential.c});
  const std::vector<double> all = gather_everywhere(flat);
  detail::Totals<D> t;
  CompensatedSum e;
  for (std::size_t at = 0; at + flat.size() <= all.size(); at += flat.size()) {
    std::size_t k = at;
    t.for_each_sum([&](CompensatedSum& s) {
      s.add(all[k]);
      s.add(all[k + 1]);
      k += 2;
    });
    e.add(all[k]);
    e.add(all[k + 1]);
  }
  for (std::size_t k = 0; k < pm.size(); ++k) {
    t.add_body(pm.mass[k], pm.pos[k], pm.vel[k]);
    if constexpr (D >= 2) {
      for (int a = (D == 2 ? 2 : 0); a < 3; ++a) t.lx[a].add(pm.spin[k][a]);
    }
  }
  Conserved c = t.value();
  if (!pm.empty()) {
    add_point_mass_pair_energy(pm, g, e);
    c.potential = e.value();
  }
  return c;
}

}  // namespace aprsph
