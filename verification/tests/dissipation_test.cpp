// The SPH viscous force of a lattice sound wave against the continuum-limit derivation's lattice
// sum (reference/analytic/sph_viscosity): the solver's own acceleration, alpha = 1 minus alpha = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "reference/analytic/sph_viscosity.hpp"
#include "solver/driver/simulation.hpp"
#include "verification/setup/lattice.hpp"

using namespace aprsph;

namespace {

// Acceleration of a 1D lattice wave v = A cos(k x), 64 per wavelength, at t = 0.
std::vector<double> wave_acceleration(double alpha, std::vector<double>* v) {
  Simulation<1> sim;
  sim.box.lo = Vec<1>::Zero();
  sim.box.hi = Vec<1>::Ones();
  sim.box.periodic.fill(true);
  sim.hydro.viscosity_switch = false;
  sim.hydro.alpha_max = alpha;
  sim.hydro.alpha_u = 0.0;
  sim.hydro.h_tolerance = 1e-12;
  const int n = 64;
  const double dx = 1.0 / n, k = 2.0 * M_PI;
  verification::lattice_points<1>(Vec<1>::Zero(), {n}, Vec<1>::Constant(dx), false, [&](const Vec<1>& x) {
    sim.particles.append(x, Vec<1>(1e-4 * std::cos(k * x[0])), dx, dx, 1.5);
  });
  sim.initialise();
  std::vector<double> a(n);
  if (v) v->resize(n);
  for (int i = 0; i < n; ++i) {
    a[i] = sim.particles.acc[i][0];
    if (v) (*v)[i] = sim.particles.vel[i][0];
  }
  return a;
}

}  // namespace

TEST(Dissipation, LatticeWaveViscousForceEqualsTheLatticeSumOfTheContinuumDerivation) {
  std::vector<double> v;
  const std::vector<double> a1 = wave_acceleration(1.0, &v), a0 = wave_acceleration(0.0, nullptr);
  double power = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) power += v[i] * (a1[i] - a0[i]) / v.size();
  const double gamma = -power / (1e-4 * 1e-4);
  // c_s = sqrt(gamma (gamma - 1) u) for the default gamma 5/3 and u = 1.5: sqrt(5/3 * 2/3 * 1.5) = 1.29.
  const double c = std::sqrt(5.0 / 3.0 * (2.0 / 3.0) * 1.5), dx = 1.0 / 64;
  const double expected = reference::av_sound_damping_rate_lattice("quintic", 1, 1.0, c, dx, 2.0 * M_PI, dx);
  // The lattice's h and m / rho are dx only to the kernel sum's bias on the lattice (the solved h is
  // dx (1 + 6e-11) here), and Omega is 1 to the same order: the two agree to that, not to round-off.
  std::printf("lattice wave: force %.9g, lattice sum %.9g\n", gamma, expected);
  EXPECT_NEAR(gamma / expected, 1.0, 1e-6);
  EXPECT_NEAR(gamma / reference::av_sound_damping_rate("quintic", 1, 1.0, c, dx, 2.0 * M_PI), 1.024, 3e-3);
}
