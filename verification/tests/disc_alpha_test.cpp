// The artificial viscosity as a disc viscosity (HydroConfig::disc_viscosity) in a Keplerian disc
// about a fixed star: the alpha_SS measured from the viscous torque across R against the Lodato &
// Price (2010, MNRAS 405, 1212, sec. 3) mapping alpha_SS = alpha_AV <h> / (2 (d + 2) H), i.e.
// <h>/(10 H) in 3D and <h>/(8 H) in 2D, in 2D and 3D; the gate shown to fail with the viscosity halved.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "solver/driver/simulation.hpp"
#include "solver/hydro/forces.hpp"
#include "verification/setup/disc.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

const double kPi = std::acos(-1.0);
const double kAlphaAv = 1.0;

// The measured over the mapped viscosity at one radius, and the <h>/H there.
struct TorqueRatio {
  double r = 0.0;
  double ratio = 0.0;
  double h_over_H = 0.0;
};

template <int D>
Simulation<D> viscous_disc(const DiscSpec& s, double& sigma0) {
  Simulation<D> sim;
  PointMassSpec<D> star;
  star.mass = s.central_mass;
  star.fixed = true;
  sim.add_point_mass(star);
  s.configure(sim.hydro.eos);
  sigma0 = add_disc<D>(sim.particles, s, sim.hydro.eos);
  auto& hc = sim.hydro;
  hc.h_fact = s.h_fact;
  hc.disc_viscosity = true;
  hc.viscosity_switch = false;
  hc.alpha_max = kAlphaAv;
  hc.alpha_min = 0.0;
  // The linear mapping: beta's quadratic term (beta |v.rhat|, with the shear 1.5 Omega h across a
  // kernel) would add a viscosity of its own.
  hc.beta = 0.0;
  sim.initialise();
  return sim;
}

// At t = 0: the viscous accelerations are the force pass with alpha minus the pass with alpha = 0
// (the pressure terms are the same sums). The pair forces are central, so the torque on the gas
// inside R, dL_in/dt = sum_{R_i < R} m_i (x_i x a_i)_z, is that of the pairs straddling R, minus
// the viscous torque G(R) = 2 pi R^3 nu Sigma |dOmega/dR| = 3 pi nu Sigma R^2 Omega (Keplerian;
// Lynden-Bell & Pringle 1974). Its nu is divided by alpha_AV c_s <h> / (2 (d + 2)), <h> the
// mass-weighted mean over the annulus |R_i - R| < 0.05 R (in 3D the column's nu-weighted mean,
// since nu is ~ h and the torque integrates rho nu over z).
template <int D>
std::vector<TorqueRatio> torque_ratios(Simulation<D>& sim, const DiscSpec& s, double sigma0,
                                       const std::vector<double>& radii, const InjectedDefects& defects) {
  auto& p = sim.particles;
  const std::vector<int> all = sim.all_indices();
  compute_forces(p, sim.tree(), sim.hydro, p.vel, p.u, all, nullptr, defects);
  const std::vector<Vec<D>> with = p.acc;
  HydroConfig inviscid = sim.hydro;
  inviscid.alpha_max = 0.0;
  const std::vector<double> alpha = p.alpha;
  std::fill(p.alpha.begin(), p.alpha.end(), 0.0);
  compute_forces(p, sim.tree(), inviscid, p.vel, p.u, all, nullptr, defects);
  p.alpha = alpha;
  std::vector<TorqueRatio> out;
  for (double R : radii) {
    double torque = 0.0, mh = 0.0, m = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double Ri = std::hypot(p.pos[i][0], p.pos[i][1]);
      const Vec<D> a = with[i] - p.acc[i];
      if (Ri < R) torque += p.mass[i] * (p.pos[i][0] * a[1] - p.pos[i][1] * a[0]);
      if (std::abs(Ri - R) < 0.05 * R) mh += p.mass[i] * p.h[i], m += p.mass[i];
    }
    const double omega = std::sqrt(s.central_mass / (R * R * R));
    const double nu = -torque / (3.0 * kPi * sigma0 * s.shape(R) * R * R * omega);
    const double h = mh / m;
    const double nu_map = kAlphaAv * s.sound_speed(R) * h * disc_viscosity_coefficient(D);
    out.push_back({R, nu / nu_map, h / s.scale_height(R)});
  }
  return out;
}

// The Lodato-Price mapping within 25% (the bound for the continuum limit of the AV with the
// h / r factor on a disordered disc whose kernel sums are not exact) at every radius away from the
// edges; halving the viscosity must break it. Measured at R = 0.8-1.4: 1.10-1.11 in 2D (<h>/H 0.51
// to 0.34), 0.89-0.97 in 3D (<h>/H 0.60 to 0.46, nearer 1 where h/H is smaller); halved, 0.55 and
// 0.45-0.48.
template <int D>
void check_mapping(const DiscSpec& s) {
  const std::vector<double> radii{0.8, 1.0, 1.2, 1.4};
  double sigma0 = 0.0;
  auto sim = viscous_disc<D>(s, sigma0);
  double worst = 0.0;
  for (const auto& t : torque_ratios<D>(sim, s, sigma0, radii, {})) {
    std::printf("D=%d R=%.2f  nu/nu_map %.4f  <h>/H %.3f\n", D, t.r, t.ratio, t.h_over_H);
    worst = std::max(worst, std::abs(t.ratio - 1.0));
  }
  EXPECT_LT(worst, 0.25);
  InjectedDefects half;
  half.set("viscosity_half");
  double best_broken = INFINITY;
  for (const auto& t : torque_ratios<D>(sim, s, sigma0, radii, half)) {
    std::printf("D=%d viscosity_half R=%.2f  nu/nu_map %.4f\n", D, t.r, t.ratio);
    best_broken = std::min(best_broken, std::abs(t.ratio - 1.0));
  }
  EXPECT_GT(best_broken, 0.25);
}

}  // namespace

// The default disc (Sigma ~ 1/R on 0.5-2, H/R = 0.05 at R = 1, c_s ~ R^-1/4), quintic at h_fact 1;
// beta = 0 (see viscous_disc) with <h>/H 0.3-0.6 at 2e4 (2D) and 1e5 (3D) particles.
TEST(DiscAlpha, LodatoPriceMapping2D) {
  DiscSpec s;
  s.n = 20000;
  check_mapping<2>(s);
}

TEST(DiscAlpha, LodatoPriceMapping3D) {
  DiscSpec s;
  s.n = 100000;
  check_mapping<3>(s);
}
