// The disc initial conditions: the placed surface density and scale height against the request,
// the rotation against the reference equilibrium, determinism from the seed, refused input, and a
// 3D disc about a fixed star that keeps its surface density for 10 orbits at its inner edge.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>

#include "reference/analytic/kepler_disc.hpp"
#include "solver/driver/simulation.hpp"
#include "solver/physics/accretion.hpp"
#include "verification/metrics/disc_profile.hpp"
#include "verification/setup/disc.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

DiscSpec spec_1e5(bool taper) {
  DiscSpec s;
  s.n = 100000;
  s.r_in = 0.5;
  s.r_out = 3.0;
  s.p = 1.0;
  s.taper = taper;
  s.h_over_r = 0.05;
  s.q = 0.25;
  s.disc_mass = 1e-3;
  return s;
}

// The requested Sigma averaged over the annulus [a, b] (mass / area), by Simpson's rule.
double bin_sigma(const DiscSpec& s, double sigma0, double a, double b) {
  const int n = 2000;
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double r = a + (b - a) * k / n, w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    sum += w * sigma0 * s.shape(r) * 2.0 * M_PI * r;
  }
  return sum * (b - a) / (3.0 * n) / (M_PI * (b * b - a * a));
}

// The mass-weighted rms scale height over the annulus: sqrt(int Sigma H^2 R dR / int Sigma R dR).
double bin_h(const DiscSpec& s, double a, double b) {
  const int n = 2000;
  double num = 0.0, den = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double r = a + (b - a) * k / n, w = s.shape(r) * r;
    num += w * s.scale_height(r) * s.scale_height(r);
    den += w;
  }
  return std::sqrt(num / den);
}

template <int D>
ParticleSet<D> placed(const DiscSpec& s, double* sigma0 = nullptr) {
  ParticleSet<D> p;
  Eos eos;
  s.configure(eos);
  const double s0 = add_disc<D>(p, s, eos);
  if (sigma0) *sigma0 = s0;
  return p;
}

// Worst relative deviation of the binned Sigma (24 logarithmic annuli) from the request.
template <int D>
double worst_sigma_error(const DiscSpec& s) {
  double sigma0 = 0.0;
  const auto p = placed<D>(s, &sigma0);
  const auto edges = log_edges(s.r_in, s.r_out, 24);
  const DiscProfile prof = disc_profile(p, edges);
  double worst = 0.0;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b)
    worst = std::max(worst, std::abs(prof.sigma[b] / bin_sigma(s, sigma0, edges[b], edges[b + 1]) - 1.0));
  return worst;
}

}  // namespace

// Mass quantiles place Sigma exactly up to the rounding of counts to whole particles: an annulus
// of ~4000 particles is off by at most one particle's mass (2.5e-4), far inside the 2%;
// shot noise of random radii (1/sqrt(4000) = 1.6%) would not be. Measured: see the message.
TEST(DiscSetup, SurfaceDensityMatchesTheRequestBinnedAt1e5) {
  for (bool taper : {false, true}) {
    const DiscSpec s = spec_1e5(taper);
    const double e2 = worst_sigma_error<2>(s), e3 = worst_sigma_error<3>(s);
    EXPECT_LT(e2, 0.02) << "2D, taper " << taper;
    EXPECT_LT(e3, 0.02) << "3D, taper " << taper;
    std::printf("worst binned Sigma error (taper %d): 2D %.2e, 3D %.2e\n", taper, e2, e3);
  }
}

// The vertical profile: the mass-weighted rms z of every annulus is the requested H (bin-averaged)
// within 2% (the sequence's quantiles give the Gaussian's second moment to ~1/n per annulus).
TEST(DiscSetup, ScaleHeightMatchesTheRequestIn3D) {
  const DiscSpec s = spec_1e5(false);
  const auto p = placed<3>(s);
  const auto edges = log_edges(s.r_in, s.r_out, 24);
  const DiscProfile prof = disc_profile(p, edges);
  double worst = 0.0;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b)
    worst = std::max(worst, std::abs(prof.h_rms[b] / bin_h(s, edges[b], edges[b + 1]) - 1.0));
  std::printf("worst binned H error: %.2e\n", worst);
  EXPECT_LT(worst, 0.02);
}

// The 2D rotation is the thin-disc equilibrium of the reference (written apart from the setup):
// v_phi^2 = v_K^2 - (p + 2q) c_s^2, to round-off.
TEST(DiscSetup, RotationIsTheReferenceEquilibriumIn2D) {
  DiscSpec s = spec_1e5(false);
  s.n = 2000;
  const auto p = placed<2>(s);
  reference::KeplerDiscParams rp;
  rp.p = s.p;
  rp.q = s.q;
  rp.h_over_r0 = s.h_over_r;
  const reference::KeplerDisc ref(rp);
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double R = p.pos[i].norm(), vphi = (p.pos[i][0] * p.vel[i][1] - p.pos[i][1] * p.vel[i][0]) / R;
    worst = std::max(worst, std::abs(vphi / ref.v_phi_2d(R) - 1.0));
    EXPECT_LT(std::abs(p.pos[i].dot(p.vel[i])), 1e-14);  // no radial velocity
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(DiscSetup, TheSameSeedGivesTheSameBits) {
  DiscSpec s = spec_1e5(true);
  s.n = 5000;
  s.seed = 7;
  const auto a = placed<3>(s), b = placed<3>(s);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.pos.data(), b.pos.data(), a.size() * sizeof(Vec<3>)), 0);
  EXPECT_EQ(std::memcmp(a.vel.data(), b.vel.data(), a.size() * sizeof(Vec<3>)), 0);
  s.seed = 8;
  const auto c = placed<3>(s);
  EXPECT_NE(std::memcmp(a.pos.data(), c.pos.data(), a.size() * sizeof(Vec<3>)), 0);
}

TEST(DiscSetup, RefusesImpossibleDiscs) {
  auto refused = [](auto mutate, const char* what) {
    DiscSpec s;
    mutate(s);
    try {
      s.validate();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted a disc with bad " << what;
  };
  refused([](DiscSpec& s) { s.r_out = s.r_in; }, "r_in must be < r_out");
  refused([](DiscSpec& s) { s.h_over_r = 0.0; }, "H/R must be > 0");
  refused([](DiscSpec& s) { s.disc_mass = -1.0; }, "disc mass");
  refused([](DiscSpec& s) { s.r_in = 0.0; }, "r_in must be > 0");
  refused([](DiscSpec& s) { s.n = 0; }, "n must be");
}

// A disc about a fixed star (locally isothermal, disc viscosity alpha_AV 0.1, individual steps),
// evolved for 10 orbits at R_in: the worst relative change of Sigma in the annuli `edges`, sampled
// after every step. The sharp edges expand into vacuum at ~c_s and launch density waves that
// cross the disc at c_s (+-35% in Sigma for H/R 0.05 across R = 1-3 in 2D); the annuli are chosen
// more than c_s t from either edge, so they see the interior's equilibrium: the rotation with its
// pressure correction, the gravity and the orbit integration (a cold disc on the orbital step
// c_orbit / Omega alone rang at +-15% from the leapfrog's eccentricity; now 0.5%).
template <int D>
double interior_sigma_change(const DiscSpec& s, const std::vector<double>& edges, double* seconds) {
  Simulation<D> sim;
  s.configure(sim.hydro.eos);
  add_disc<D>(sim.particles, s, sim.hydro.eos);
  PointMassSpec<D> star;
  star.mass = s.central_mass;
  star.fixed = true;
  star.r_acc = star.r_acc_inner = 0.9 * s.r_in;  // gas spreading inside it leaves (an inner boundary)
  sim.add_point_mass(star);
  sim.add_module(std::make_unique<Accretion<D>>());
  sim.hydro.kernel = kernels::KernelKind::cubic;
  sim.hydro.disc_viscosity = true;
  sim.hydro.viscosity_switch = false;
  sim.hydro.alpha_max = 0.1;
  sim.integrator.individual_timesteps = true;
  const auto start = std::chrono::steady_clock::now();
  sim.initialise();
  const DiscProfile before = disc_profile(sim.particles, edges);
  const double t_end = 10.0 * 2.0 * M_PI * std::pow(s.r_in, 1.5);
  double worst = 0.0;
  while (sim.time < t_end) {
    sim.step();
    const DiscProfile now = disc_profile(sim.particles, edges);
    for (std::size_t b = 0; b < before.sigma.size(); ++b)
      worst = std::max(worst, std::abs(now.sigma[b] / before.sigma[b] - 1.0));
  }
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return worst;
}

// H/R 0.02 at R = 1 (c_s t = 1.26 over 10 orbits at R_in = 1), R = 1-6, annuli 2.4-3.8, 8000
// particles (h/H ~ 2 in the midplane: the vertical structure is not resolved, the radial
// equilibrium is what is tested). Measured 7.3% (4.6% with 20000 particles: it falls with
// resolution), bound 10%; the star's pull 2% too strong for the rotation gives 16.9%.
TEST(DiscSetup, A3DDiscKeepsItsSurfaceDensityFor10OrbitsAwayFromItsEdges) {
  DiscSpec s;
  s.n = 8000;
  s.r_in = 1.0;
  s.r_out = 6.0;
  s.h_over_r = 0.02;
  s.disc_mass = 1e-4;
  s.h_fact = 1.2;
  double seconds = 0.0;
  const double worst = interior_sigma_change<3>(s, log_edges(2.4, 3.8, 6), &seconds);
  std::printf("3D disc, 10 orbits: worst interior Sigma change %.3e (%.1f s)\n", worst, seconds);
  EXPECT_LT(worst, 0.10);
}
