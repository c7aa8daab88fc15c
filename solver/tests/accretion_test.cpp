// Accretion onto point masses (Bate, Bonnell & Price 1995): mass, momentum and angular momentum of
// gas plus point masses (spins included) unchanged to round-off for random particles, the energy
// sink term equal to the energy difference computed here independently, and each acceptance test
// (radius, inner radius, angular momentum, boundedness, most bound) on hand-made particles.
#include <gtest/gtest.h>

#include <random>

#include "solver/driver/conserved.hpp"
#include "solver/physics/accretion.hpp"

using namespace aprsph;

namespace {

// Kinetic + thermal + Newtonian potential (no softening) of gas and point masses, written apart
// from the solver's totals.
double direct_energy(const Simulation<3>& sim) {
  const auto& p = sim.particles;
  const auto& pm = sim.point_masses;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass[i] * p.vel[i].squaredNorm() + p.mass[i] * p.u[i];
    for (std::size_t k = 0; k < pm.size(); ++k) e -= p.mass[i] * pm.mass[k] / (p.pos[i] - pm.pos[k]).norm();
  }
  for (std::size_t k = 0; k < pm.size(); ++k) {
    e += 0.5 * pm.mass[k] * pm.vel[k].squaredNorm();
    for (std::size_t l = k + 1; l < pm.size(); ++l) e -= pm.mass[k] * pm.mass[l] / (pm.pos[k] - pm.pos[l]).norm();
  }
  return e;
}

// Two live point masses and 400 random gas particles, a third of them inside an accretion radius,
// with random velocities: some bound, some not.
Simulation<3> random_scene(unsigned seed) {
  Simulation<3> sim;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    PointMassSpec<3> s;
    s.pos = Vec<3>(k ? 1.0 : -1.0, 0.1 * u(rng), 0.1 * u(rng));
    s.vel = Vec<3>(0.1 * u(rng), k ? 0.5 : -0.5, 0.1 * u(rng));
    s.mass = k ? 0.4 : 0.6;
    s.r_acc = 0.5;
    s.r_acc_inner = 0.05;
    sim.add_point_mass(s);
  }
  for (int i = 0; i < 400; ++i) {
    // A third about each point mass (within 0.6 of it, moving up to 1.5 relative to it), a third
    // anywhere in the box.
    const int near = i % 3;
    const Vec<3> c = near < 2 ? sim.point_masses.pos[near] : Vec<3>::Zero();
    const Vec<3> w = near < 2 ? sim.point_masses.vel[near] : Vec<3>::Zero();
    const double reach = near < 2 ? 0.35 : 1.2;
    const Vec<3> x = c + Vec<3>((near < 2 ? 0.35 : 2.0) * u(rng), reach * u(rng), reach * u(rng));
    const Vec<3> v = w + Vec<3>(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
    sim.particles.append(x, v, 1e-3 * (1.0 + 0.5 * u(rng)), 0.2, 0.1 * (1.0 + u(rng)));
  }
  sim.hydro.eos.kind = Eos::Kind::isothermal;
  sim.hydro.eos.cs_iso = 0.1;
  sim.add_module(std::make_unique<Accretion<3>>());
  return sim;
}

}  // namespace

TEST(Accretion, ConservesMassMomentumAndAngularMomentumForRandomParticles) {
  for (unsigned seed : {1u, 2u, 3u}) {
    auto sim = random_scene(seed);
    sim.initialise();
    const Conserved a = conserved_totals(sim.particles, sim.point_masses, sim.gravity);
    const double e_a = direct_energy(sim);
    const std::size_t n_before = sim.particles.size();
    sim.modules()[0]->before_step(sim);
    const std::size_t accreted = n_before - sim.particles.size();
    ASSERT_GT(accreted, 10u) << "seed " << seed;                 // the test sees accretion
    ASSERT_LT(accreted, 200u) << "seed " << seed;                // and particles refused
    EXPECT_EQ(sim.point_masses.n_accreted[0] + sim.point_masses.n_accreted[1], accreted);
    const Conserved b = conserved_totals(sim.particles, sim.point_masses, sim.gravity);
    // Round-off: each merger is a handful of roundings of O(1) quantities.
    EXPECT_LT(std::abs(b.mass - a.mass) / a.mass, 1e-15);
    for (int c = 0; c < 3; ++c) {
      EXPECT_LT(std::abs(b.momentum[c] - a.momentum[c]) / a.momentum_scale, 1e-15) << "axis " << c;
      EXPECT_LT(std::abs(b.angular_momentum[c] - a.angular_momentum[c]) / a.angular_scale, 1e-15) << "axis " << c;
    }
    // The sink term is the energy the mergers removed (kinetic of the relative motion, thermal,
    // and the pair potential), here from the independent sum: to round-off of the totals.
    const double removed = sim.modules()[0]->energy_removed();
    EXPECT_NEAR(removed, e_a - direct_energy(sim), 1e-13 * std::abs(e_a)) << "seed " << seed;
    EXPECT_LT(removed, 0.0);  // bound gas: merging releases binding energy into the sink (E rises)
  }
}

namespace {

// One point mass of mass 1 at the origin (r_acc 0.1, inner 0.02) and one test particle.
int target(const Vec<3>& x, const Vec<3>& v, double inner = 0.02) {
  ParticleSet<3> p;
  p.append(x, v, 1e-6, 0.01, 0.0);
  PointMassSet<3> pm;
  PointMassSpec<3> s;
  s.r_acc = 0.1;
  s.r_acc_inner = inner;
  pm.add(s, 1);
  return accreting_point_mass(p, pm, 0);
}

}  // namespace

TEST(Accretion, AcceptanceTests) {
  const Vec<3> x(0.08, 0.0, 0.0);
  // Bound (v^2/2 - 1/r = -12.5 + v^2/2) with |j|^2 = 0.0064 v^2 < M r_acc = 0.1 for v < 3.95.
  EXPECT_EQ(target(x, Vec<3>(0.0, 3.0, 0.0)), 0);
  EXPECT_EQ(target(x, Vec<3>(-3.0, 0.0, 0.0)), 0);  // radial infall: j = 0
  // Bound (v^2 = 20.25 < 25) but |j|^2 = 0.1296 > 0.1: it can orbit outside r_acc.
  EXPECT_EQ(target(x, Vec<3>(0.0, 4.5, 0.0)), -1);
  // Unbound, falling straight in (v^2 = 36 > 2 M / r = 25): crosses the radius, not accreted.
  EXPECT_EQ(target(x, Vec<3>(-6.0, 0.0, 0.0)), -1);
  // Outside the radius: never.
  EXPECT_EQ(target(Vec<3>(0.1001, 0.0, 0.0), Vec<3>::Zero()), -1);
  // Inside the inner radius: accreted whatever its velocity.
  EXPECT_EQ(target(Vec<3>(0.01, 0.0, 0.0), Vec<3>(-60.0, 50.0, 0.0)), 0);
  EXPECT_EQ(target(Vec<3>(0.01, 0.0, 0.0), Vec<3>(-60.0, 50.0, 0.0), 0.0), -1);  // without one: refused
}

// A particle inside both accretion radii and bound to both goes to the one it is more bound to,
// whichever comes first in index order.
TEST(Accretion, TheMostBoundPointMassTakesTheParticle) {
  for (bool heavy_first : {true, false}) {
    ParticleSet<3> p;
    p.append(Vec<3>(0.0, 0.0, 0.0), Vec<3>::Zero(), 1e-6, 0.01, 0.0);
    PointMassSet<3> pm;
    for (int k = 0; k < 2; ++k) {
      PointMassSpec<3> s;
      const bool heavy = (k == 0) == heavy_first;
      s.pos = Vec<3>(heavy ? 0.1 : -0.1, 0.0, 0.0);
      s.mass = heavy ? 1.0 : 0.5;  // e = -10 against -5
      s.r_acc = 0.15;
      pm.add(s, 10 + k);
    }
    EXPECT_EQ(accreting_point_mass(p, pm, 0), heavy_first ? 0 : 1);
  }
}

// The series rows and the point masses' ledger agree: summed dm_step per point mass equals its
// accreted mass, the row's cumulative figure the point mass's, and the sink term the module's.
TEST(Accretion, TheSeriesAgreesWithThePointMasses) {
  auto sim = random_scene(4);
  sim.initialise();
  sim.modules()[0]->before_step(sim);
  const auto* acc = dynamic_cast<const Accretion<3>*>(sim.modules()[0].get());
  ASSERT_NE(acc, nullptr);
  ASSERT_FALSE(acc->rows().empty());
  const auto& pm = sim.point_masses;
  for (std::size_t k = 0; k < pm.size(); ++k) {
    double dm = 0.0;
    long n = 0;
    const AccretionRow* last = nullptr;
    for (const auto& r : acc->rows()) {
      if (r.id != pm.id[k]) continue;
      dm += r.dm_step;
      n += r.n_step;
      last = &r;
    }
    ASSERT_NE(last, nullptr) << "point mass " << k;
    EXPECT_EQ(last->mass, pm.mass[k]);
    EXPECT_EQ(last->accreted_mass, pm.accreted_mass[k]);
    EXPECT_DOUBLE_EQ(dm, pm.accreted_mass[k]);
    EXPECT_EQ(static_cast<unsigned long>(n), pm.n_accreted[k]);
  }
  EXPECT_EQ(acc->rows().back().energy_removed, acc->energy_removed());
}
