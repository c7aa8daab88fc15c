// Shear viscosity against the decay of a periodic shear wave v_y = A sin(k x), which the
// Navier-Stokes equations damp as exp(-nu k^2 t) (div v = 0, no advection): the physical viscosity
// (constant nu) to 2% in 2D and 3D, and the artificial viscosity as a disc viscosity at the rate
// of nu = alpha c_s h / (2 (d + 2)); each gate shown to fail with the viscosity halved.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "solver/driver/simulation.hpp"
#include "verification/setup/lattice.hpp"

using namespace aprsph;

namespace {

const double kPi = std::acos(-1.0);

// Which viscosity acts: the physical one with this nu, or the disc form of the artificial one
// with this alpha (beta = 0, no switch); and the isothermal sound speed.
struct Route {
  bool physical = true;
  double nu = 0.0;
  double alpha = 0.0;
  double cs = 1.0;
};

struct Decay {
  double nu = 0.0;      // fitted from the amplitude's decay rate, -d ln A / dt / k^2
  double mean_h = 0.0;  // over all particles and output times
};

// A close-packed lattice of n[0] x n[1] (x n[2]) particles, spacing 1 / n[0] in x, filling a
// periodic box of unit length in x and density 1; isothermal, artificial viscosity off unless the
// route is the disc viscosity.
template <int D>
Simulation<D> shear_wave(const std::array<int, D>& n, double amplitude, const Route& route) {
  Simulation<D> sim;
  const double dx = 1.0 / n[0];
  const Vec<D> spacing = verification::regular_spacing<D>(dx, true);
  for (int k = 0; k < D; ++k) {
    sim.box.hi[k] = n[k] * spacing[k];
    sim.box.periodic[k] = true;
  }
  double volume = 1.0;
  for (int k = 0; k < D; ++k) volume *= sim.box.hi[k];
  long total = 1;
  for (int k = 0; k < D; ++k) total *= n[k];
  const double m = volume / static_cast<double>(total);
  const double h0 = std::pow(m, 1.0 / D);
  verification::lattice_points<D>(Vec<D>::Zero(), n, spacing, true, [&](const Vec<D>& x) {
    Vec<D> v = Vec<D>::Zero();
    v[1] = amplitude * std::sin(2.0 * kPi * x[0]);
    sim.particles.append(x, v, m, h0, 0.0);
  });
  auto& hc = sim.hydro;
  hc.eos.kind = Eos::Kind::isothermal;
  hc.eos.cs_iso = route.cs;
  hc.h_tolerance = 1e-10;
  hc.viscosity_switch = false;
  hc.alpha_min = 0.0;
  hc.beta = 0.0;
  if (route.physical) {
    hc.alpha_max = 0.0;
    hc.shear_viscosity = HydroConfig::ShearViscosity::constant;
    hc.nu = route.nu;
  } else {
    hc.alpha_max = route.alpha;
    hc.disc_viscosity = true;
  }
  return sim;
}

// The amplitude of v_y on sin(k x) by least squares over every particle.
template <int D>
double amplitude(const ParticleSet<D>& p, double k) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s = std::sin(k * p.pos[i][0]);
    num += p.vel[i][1] * s;
    den += s * s;
  }
  return num / den;
}

// Runs to t_end, measuring the amplitude at n_out + 1 evenly spaced times (t = 0 included), and
// fits ln A = a - nu k^2 t by least squares.
template <int D>
Decay measure(const std::array<int, D>& n, const Route& route, double t_end, int n_out,
              const InjectedDefects& defects = {}) {
  auto sim = shear_wave<D>(n, 0.01, route);
  sim.defects = defects;
  sim.initialise();
  const double k = 2.0 * kPi;
  std::vector<double> t, lna;
  double h_sum = 0.0;
  for (int o = 0; o <= n_out; ++o) {
    const double target = t_end * o / n_out;
    while (sim.time < target * (1.0 - 1e-12)) sim.step(target - sim.time);
    t.push_back(sim.time);
    lna.push_back(std::log(amplitude(sim.particles, k)));
    for (double h : sim.particles.h) h_sum += h;
  }
  const int m = static_cast<int>(t.size());
  double tm = 0.0, am = 0.0;
  for (int i = 0; i < m; ++i) tm += t[i] / m, am += lna[i] / m;
  double stt = 0.0, sta = 0.0;
  for (int i = 0; i < m; ++i) stt += (t[i] - tm) * (t[i] - tm), sta += (t[i] - tm) * (lna[i] - am);
  Decay d;
  d.nu = -(sta / stt) / (k * k);
  d.mean_h = h_sum / (static_cast<double>(m) * static_cast<double>(sim.particles.size()));
  return d;
}

InjectedDefects half_viscosity() {
  InjectedDefects d;
  d.set("viscosity_half");
  return d;
}

// The physical viscosity: decay time 1 / (nu k^2) = 2.5, the run covers 0.4 of it. The shear wave
// is a pressure-free solution, but an SPH lattice under pressure has a spurious shear rigidity
// (a restoring force ~ c_s^2 on the sheared lattice) that feeds the mode back as t^2; at c_s = 1
// it bends the 3D fit by 8%, at c_s = 0.1 by under 0.1%, so the test runs at c_s = 0.1.
const double kNu = 0.01;
const double kPhysicalEnd = 1.0;
const Route kPhysical{true, kNu, 0.0, 0.1};

double physical_error(const Decay& d, int dim) {
  const double err = d.nu / kNu - 1.0;
  std::printf("%dD physical viscosity: fitted nu %.6g, relative error %+.4f\n", dim, d.nu, err);
  return err;
}

// The disc form of the artificial viscosity: nu = alpha c_s h / (2 (d + 2)). Against the lattice
// rigidity above it competes as 1 / (alpha k h)^2 (rigidity ~ c_s^2 k^2, decay time ~ 1 / (alpha
// c_s h k^2)), so alpha is raised above 1 (at alpha = 1 the 3D fit falls to 0.4 of the mapping by
// t = 3); the mapping itself is linear in alpha. In 2D alpha = 2: at alpha = 4 the Courant step
// (signal speed c_s, no viscous criterion) gives nu dt / h^2 = 0.15 and the wave grows. The runs
// decay by about a quarter.
template <int D>
constexpr double kAlphaAv = D == 2 ? 2.0 : 4.0;
template <int D>
constexpr double kAvEnd = D == 2 ? 2.0 : 0.75;

template <int D>
double av_ratio(const std::array<int, D>& n, const InjectedDefects& defects = {}) {
  const double alpha = kAlphaAv<D>;
  const Decay d = measure<D>(n, {false, 0.0, alpha, 1.0}, kAvEnd<D>, 10, defects);
  const double ratio = d.nu / (alpha * 1.0 * d.mean_h * disc_viscosity_coefficient(D));
  std::printf("%dD disc AV, alpha %g: fitted nu %.6g, <h> %.6g, nu / (alpha c_s <h> / %d) = %.4f\n", D, alpha, d.nu,
              d.mean_h, 2 * (D + 2), ratio);
  return ratio;
}

}  // namespace

// 64 x 8 particles (k h = 0.09) in 2D, 32 x 8 x 8 (k h = 0.17) in 3D: the fitted rate to 2% of
// nu k^2 (the bound; the SPH second derivative from two smoothed first derivatives errs
// by O((k h)^2), measured -1.5% in 3D).
TEST(ShearWaveViscosity, PhysicalNu2D) {
  const double err = physical_error(measure<2>({64, 8}, kPhysical, kPhysicalEnd, 10), 2);
  EXPECT_LT(std::abs(err), 0.02);
}

TEST(ShearWaveViscosity, PhysicalNu3D) {
  const double err = physical_error(measure<3>({32, 8, 8}, kPhysical, kPhysicalEnd, 10), 3);
  EXPECT_LT(std::abs(err), 0.02);
}

// The 2% gate rejects a solver whose viscous stress is halved (fitted nu near nu / 2).
TEST(ShearWaveViscosity, PhysicalGateCatchesHalfViscosity) {
  EXPECT_GT(std::abs(physical_error(measure<2>({64, 8}, kPhysical, kPhysicalEnd, 10, half_viscosity()), 2)), 0.02);
  EXPECT_GT(std::abs(physical_error(measure<3>({32, 8, 8}, kPhysical, kPhysicalEnd, 10, half_viscosity()), 3)), 0.02);
}

// The continuum limit of the disc AV is nu = alpha c_s h / (2 (d + 2)) exactly (Lodato & Price
// 2010 eqs. 34-38; Murray 1996). Measured 0.978 of it in 2D and 0.989 in 3D (the O((k h)^2)
// smoothing and the residual lattice rigidity); the gate is 5%, twice the larger miss.
TEST(ShearWaveViscosity, DiscArtificialViscosity2D) {
  const double ratio = av_ratio<2>({64, 8});
  EXPECT_LT(std::abs(ratio - 1.0), 0.05);
}

TEST(ShearWaveViscosity, DiscArtificialViscosity3D) {
  const double ratio = av_ratio<3>({32, 8, 8});
  EXPECT_LT(std::abs(ratio - 1.0), 0.05);
}

// The 5% gate rejects the disc AV with its coefficient halved.
TEST(ShearWaveViscosity, DiscArtificialViscosityGateCatchesHalfViscosity) {
  EXPECT_GT(std::abs(av_ratio<2>({64, 8}, half_viscosity()) - 1.0), 0.05);
  EXPECT_GT(std::abs(av_ratio<3>({32, 8, 8}, half_viscosity()) - 1.0), 0.05);
}

// The switch's source over a sliver of a step: div v changes by noise (1e-7) over 1e-12 of time.
// Over the step alone that is A = 1e5, h^2 A = 1e3 c^2, and alpha jumps to alpha_max; with the
// interval floored at dt_wanted / 1024 (dt_wanted = 1) the source is 1e-4 and alpha stays near 0.
TEST(ViscositySwitch, ASliverOfAStepDoesNotFireIt) {
  ParticleSet<1> p;
  p.append(Vec<1>(0.0), Vec<1>(0.0), 1.0, 0.1, 1.0);
  p.rho[0] = 1.0;
  p.alpha[0] = 0.0;
  p.divv[0] = -1e-7;
  HydroConfig cfg;
  cfg.alpha_min = 0.0;
  const std::vector<double> u{1.0}, divv_old{0.0};
  const std::vector<int> active{0};
  ParticleSet<1> q = p;
  update_viscosity_switch(q, cfg, u, divv_old, 1e-12, active);
  EXPECT_GT(q.alpha[0], 0.99 * cfg.alpha_max);
  const std::vector<double> dt_wanted{1.0};
  update_viscosity_switch(p, cfg, u, divv_old, 1e-12, active, {}, &dt_wanted);
  EXPECT_LT(p.alpha[0], 1e-5 * cfg.alpha_max);
}
