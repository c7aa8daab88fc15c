// Density/h iteration on lattices and random sets; exact momentum and energy conservation of the
// pairwise force and energy equations with mixed (factor-2) masses.
#include <gtest/gtest.h>

#include <random>

#include "solver/hydro/density.hpp"
#include "solver/hydro/forces.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

template <int D>
void lattice_density(kernels::KernelKind kernel, double h_fact, double bias_bound) {
  ParticleSet<D> p;
  Box<D> box;
  box.periodic.fill(true);
  const int n = D == 1 ? 64 : D == 2 ? 24 : 12;
  test_util::fill_lattice(p, box, n, 1.0, 1.0, 1.0);  // start h away from the answer on purpose
  HydroConfig cfg;
  cfg.kernel = kernel;
  cfg.h_fact = h_fact;
  NeighbourTree<D> tree;
  tree.build(p.pos, p.h, box);
  const auto active = [&] { std::vector<int> a(p.size()); std::iota(a.begin(), a.end(), 0); return a; }();
  compute_density(p, tree, box, cfg, p.vel, active);
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Converged: rho(h) from the kernel sum equals m (h_fact/h)^d to the iteration tolerance.
    EXPECT_NEAR(p.rho[i], p.rho[0], 1e-9) << "lattice symmetry broken at " << i;
    EXPECT_NEAR(p.rho[i] / density_from_h<D>(p.mass[i], p.h[i], h_fact), 1.0, 1e-12);
  }
  // A lattice sum differs from the continuum by a small kernel-dependent bias.
  EXPECT_NEAR(p.rho[0], 1.0, bias_bound) << kernels::kernel_name(kernel) << " D=" << D;
  EXPECT_GT(p.omega[0], 0.5);
  EXPECT_LT(p.omega[0], 1.5);
}

template <int D>
struct RandomScene {
  ParticleSet<D> p;
  Box<D> box;
  NeighbourTree<D> tree;
  HydroConfig cfg;
  std::vector<int> active;
  explicit RandomScene(unsigned seed, int n, bool number_density_h = false, bool mixed_mass = true) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    box.periodic.fill(true);
    const double h0 = 1.2 * std::pow(1.0 / n, 1.0 / D);
    for (int i = 0; i < n; ++i) {
      Vec<D> v;
      for (int k = 0; k < D; ++k) v[k] = u(rng) - 0.5;
      const double m = (u(rng) < 0.5 || !mixed_mass ? 1.0 : 0.5) / n;  // factor-2 ratio, as across APR levels
      p.append(test_util::random_point(rng, box), v, m, h0, 0.5 + u(rng));
      p.alpha.back() = u(rng);
    }
    cfg.kernel = kernels::KernelKind::wendland2;
    cfg.h_fact = 1.2;
    cfg.eos.gamma = 5.0 / 3.0;
    cfg.number_density_h = number_density_h;
    tree.build(p.pos, p.h, box);
    active.resize(p.size());
    std::iota(active.begin(), active.end(), 0);
    compute_density(p, tree, box, cfg, p.vel, active);
    tree.refit(p.pos, p.h);
  }
};

}  // namespace

// Bounds: the measured lattice bias of each kernel (1D cubic 1.8e-3, others below 1e-3 in 1D/2D and
// about 1e-2 for the 2h-support kernels in 3D) with headroom; a misnormalised kernel is off by O(1).
TEST(Density, LatticeWithinKernelBias1D) {
  lattice_density<1>(kernels::KernelKind::cubic, 1.2, 3e-3);
  lattice_density<1>(kernels::KernelKind::quintic, 1.0, 1e-3);
}
TEST(Density, LatticeWithinKernelBias2D) {
  lattice_density<2>(kernels::KernelKind::quintic, 1.0, 1e-3);
  lattice_density<2>(kernels::KernelKind::wendland2, 1.3, 2e-2);
}
TEST(Density, LatticeWithinKernelBias3D) {
  lattice_density<3>(kernels::KernelKind::cubic, 1.2, 1e-2);
  lattice_density<3>(kernels::KernelKind::wendland2, 1.3, 3e-2);
  lattice_density<3>(kernels::KernelKind::wendland6, 1.6, 3e-2);
}

TEST(Density, IterationConvergesOnRandomMixedMass) {
  RandomScene<3> s(42, 2000);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    EXPECT_GT(s.p.rho[i], 0.0);
    EXPECT_NEAR(s.p.rho[i] / density_from_h<3>(s.p.mass[i], s.p.h[i], s.cfg.h_fact), 1.0, 1e-12);
  }
}

template <int D>
void momentum_conserved() {
  RandomScene<D> s(7 + D, D == 1 ? 300 : D == 2 ? 1200 : 3000);
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  Vec<D> total = Vec<D>::Zero();
  double scale = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    total += s.p.mass[i] * s.p.acc[i];
    scale += s.p.mass[i] * s.p.acc[i].norm();
  }
  // Pairwise antisymmetric forces: the sum cancels to round-off (relative 1e-13, issue 2).
  EXPECT_LT(total.norm() / scale, 1e-13) << "D=" << D;
}

TEST(Forces, MomentumConservedToRoundOff1D) { momentum_conserved<1>(); }
TEST(Forces, MomentumConservedToRoundOff2D) { momentum_conserved<2>(); }
TEST(Forces, MomentumConservedToRoundOff3D) { momentum_conserved<3>(); }

template <int D>
void energy_rate_zero() {
  RandomScene<D> s(11 + D, D == 1 ? 300 : D == 2 ? 1200 : 3000);
  s.cfg.alpha_max = 0.0;
  s.cfg.beta = 0.0;
  s.cfg.alpha_u = 0.0;
  std::fill(s.p.alpha.begin(), s.p.alpha.end(), 0.0);
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  double dedt = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const double a = s.p.mass[i] * s.p.vel[i].dot(s.p.acc[i]);
    const double b = s.p.mass[i] * s.p.dudt[i];
    dedt += a + b;
    scale += std::abs(a) + std::abs(b);
  }
  EXPECT_LT(std::abs(dedt) / scale, 1e-13) << "D=" << D;
}

TEST(Forces, EnergyRateZeroWithoutDissipation1D) { energy_rate_zero<1>(); }
TEST(Forces, EnergyRateZeroWithoutDissipation2D) { energy_rate_zero<2>(); }
TEST(Forces, EnergyRateZeroWithoutDissipation3D) { energy_rate_zero<3>(); }

TEST(Forces, DissipationOnlyHeats) {
  // With viscosity and conductivity on, total energy still conserved (dE/dt = 0 to round-off).
  RandomScene<3> s(99, 2000);
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  double dedt = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    dedt += s.p.mass[i] * (s.p.vel[i].dot(s.p.acc[i]) + s.p.dudt[i]);
    scale += s.p.mass[i] * (std::abs(s.p.vel[i].dot(s.p.acc[i])) + std::abs(s.p.dudt[i]));
  }
  EXPECT_LT(std::abs(dedt) / scale, 1e-13);
}

TEST(Forces, DroppedGradHChangesForces) {
  RandomScene<2> s(5, 800);
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  const auto good = s.p.acc;
  InjectedDefects bad;
  bad.drop_grad_h = true;
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active, nullptr, bad);
  double diff = 0.0;
  for (std::size_t i = 0; i < good.size(); ++i) diff += (good[i] - s.p.acc[i]).norm();
  EXPECT_GT(diff, 0.0);
}

// ---- Number-density smoothing lengths (HydroConfig::number_density_h, Hopkins 2013) ----------

// With equal masses n = rho/m, so h, rho, Omega, div v and the forces are those of the mass-based
// scheme; only the order of floating-point operations differs (bound: 1e-10 relative, the h
// tolerance of 1e-12 used here times the condition of the sums).
TEST(NumberDensityH, EqualMassesGiveTheMassBasedScheme) {
  RandomScene<3> a(21, 1500, false, false), b(21, 1500, true, false);
  a.cfg.h_tolerance = b.cfg.h_tolerance = 1e-12;
  compute_density(a.p, a.tree, a.box, a.cfg, a.p.vel, a.active);
  compute_density(b.p, b.tree, b.box, b.cfg, b.p.vel, b.active);
  a.tree.refit(a.p.pos, a.p.h);
  b.tree.refit(b.p.pos, b.p.h);
  compute_forces(a.p, a.tree, a.cfg, a.p.vel, a.p.u, a.active);
  compute_forces(b.p, b.tree, b.cfg, b.p.vel, b.p.u, b.active);
  double acc_scale = 0.0;
  for (std::size_t i = 0; i < a.p.size(); ++i) acc_scale = std::max(acc_scale, a.p.acc[i].norm());
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    EXPECT_NEAR(b.p.h[i] / a.p.h[i], 1.0, 1e-10);
    EXPECT_NEAR(b.p.rho[i] / a.p.rho[i], 1.0, 1e-10);
    EXPECT_NEAR((b.p.acc[i] - a.p.acc[i]).norm() / acc_scale, 0.0, 1e-9);
  }
}

// The psi term is the whole point: d rho_i/dt = -rho_i div v_i must equal the rate of the converged
// kernel sum when every particle moves with its velocity and h is re-solved (central difference over
// +-dt/2, error O(dt^2), measured 2.4e-6 at dt = 1e-5 and 1e-7 at 2e-6; a missing or wrong psi is off by O(Omega - 1), percent).
TEST(NumberDensityH, DensityRateMatchesFiniteDifference) {
  const double dt = 2e-6;
  RandomScene<2> s(31, 1000, true);
  s.cfg.h_tolerance = 1e-14;
  compute_density(s.p, s.tree, s.box, s.cfg, s.p.vel, s.active);
  auto shifted = [&](double t) {
    auto q = s.p;
    for (std::size_t i = 0; i < q.size(); ++i) {
      q.pos[i] += t * q.vel[i];
      s.box.wrap(q.pos[i]);
    }
    NeighbourTree<2> tree;
    tree.build(q.pos, q.h, s.box);
    compute_density(q, tree, s.box, s.cfg, q.vel, s.active);
    return q.rho;
  };
  const auto ahead = shifted(0.5 * dt), behind = shifted(-0.5 * dt);
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const double rate = -s.p.rho[i] * s.p.divv[i];
    worst = std::max(worst, std::abs((ahead[i] - behind[i]) / dt - rate));
    scale = std::max(scale, std::abs(rate));
  }
  EXPECT_LT(worst / scale, 1e-6);
}

// Mixed factor-2 masses: the pair terms stay antisymmetric, so momentum and (without dissipation)
// energy are conserved to round-off as in the mass-based scheme (relative 1e-13).
TEST(NumberDensityH, ConservesMomentumAndEnergyWithMixedMasses) {
  RandomScene<3> s(41, 2000, true);
  s.cfg.alpha_u = 0.0;
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  Vec<3> total = Vec<3>::Zero();
  double scale = 0.0, dedt = 0.0, escale = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    total += s.p.mass[i] * s.p.acc[i];
    scale += s.p.mass[i] * s.p.acc[i].norm();
    dedt += s.p.mass[i] * (s.p.vel[i].dot(s.p.acc[i]) + s.p.dudt[i]);
    escale += s.p.mass[i] * (std::abs(s.p.vel[i].dot(s.p.acc[i])) + std::abs(s.p.dudt[i]));
  }
  EXPECT_LT(total.norm() / scale, 1e-13);
  EXPECT_LT(std::abs(dedt) / escale, 1e-13);
}

// ---- Thomas & Couchman force gradient (HydroConfig::peak_gradient) ------------------------------

// The peak of |df| is where d^2f/dq^2 = 0: for the M4 cubic f'' = 1.5 (2 - q) - 6 (1 - q) on
// q < 1, zero at q = 2/3; for the quintic the root in (0, 1) of (3-q)^3 - 6 (2-q)^3 + 15 (1-q)^3.
// Inside the peak the modified gradient is constant, outside it is the kernel's own.
TEST(PeakGradient, PeakWhereTheSecondDerivativeVanishes) {
  using kernels::PeakGradient;
  EXPECT_NEAR(PeakGradient<kernels::Cubic>::q0(), 2.0 / 3.0, 1e-6);
  const double q5 = PeakGradient<kernels::Quintic>::q0();
  const double g = std::pow(3 - q5, 3) - 6 * std::pow(2 - q5, 3) + 15 * std::pow(1 - q5, 3);
  EXPECT_NEAR(g, 0.0, 1e-5);
  EXPECT_GT(q5, 0.7);
  EXPECT_LT(q5, 0.8);
  for (double q : {0.01, 0.3, 0.6}) EXPECT_EQ(PeakGradient<kernels::Quintic>::df(q), kernels::Quintic::df(q5));
  for (double q : {0.9, 1.5, 2.5}) EXPECT_EQ(PeakGradient<kernels::Quintic>::df(q), kernels::Quintic::df(q));
  // |df| is the largest at the peak: the modified gradient never weakens a repulsion.
  for (double q = 0.0; q < 3.0; q += 0.01)
    EXPECT_LE(std::abs(kernels::Quintic::df(q)), std::abs(kernels::Quintic::df(q5)) * (1 + 1e-12));
}

// The modified gradient enters the force and energy equations through the same pair terms, so
// momentum and (without dissipation) energy stay conserved to round-off; it changes the forces of
// a random scene (where pairs closer than 0.76 h exist), so the option is not a no-op.
TEST(PeakGradient, ConservesMomentumAndEnergyAndChangesCloseForces) {
  RandomScene<3> s(43, 2000);
  s.cfg.kernel = kernels::KernelKind::quintic;
  s.cfg.h_fact = 1.0;
  compute_density(s.p, s.tree, s.box, s.cfg, s.p.vel, s.active);
  s.tree.refit(s.p.pos, s.p.h);
  s.cfg.alpha_u = 0.0;
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  const std::vector<Vec<3>> plain = s.p.acc;
  s.cfg.peak_gradient = true;
  compute_forces(s.p, s.tree, s.cfg, s.p.vel, s.p.u, s.active);
  Vec<3> total = Vec<3>::Zero();
  double scale = 0.0, dedt = 0.0, escale = 0.0, changed = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    total += s.p.mass[i] * s.p.acc[i];
    scale += s.p.mass[i] * s.p.acc[i].norm();
    dedt += s.p.mass[i] * (s.p.vel[i].dot(s.p.acc[i]) + s.p.dudt[i]);
    escale += s.p.mass[i] * (std::abs(s.p.vel[i].dot(s.p.acc[i])) + std::abs(s.p.dudt[i]));
    changed = std::max(changed, (s.p.acc[i] - plain[i]).norm() / plain[i].norm());
  }
  EXPECT_LT(total.norm() / scale, 1e-13);
  EXPECT_LT(std::abs(dedt) / escale, 1e-13);
  EXPECT_GT(changed, 1e-3);
}
