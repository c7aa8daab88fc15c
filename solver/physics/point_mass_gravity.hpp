// Gravity of point masses (G = 1): point mass -> gas with the named softening, gas -> point mass
// as the exact mirror of every gas kick (so gas + point-mass momentum and angular momentum are
// conserved to round-off, with global and individual timesteps alike), point mass <-> point mass
// by direct summation; the timestep criteria for both, and the potential energy. In 2D the 3D
// Newtonian law acts in the plane (razor-thin discs), as in the circumbinary code comparisons.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "solver/core/box.hpp"
#include "solver/core/compensated_sum.hpp"
#include "solver/core/error.hpp"
#include "solver/hydro/hydro_config.hpp"
#include "solver/particles/particle_set.hpp"
#include "solver/particles/point_mass_set.hpp"
#include "solver/physics/softening.hpp"

namespace aprsph {

struct GravityConfig {
  Softening softening = Softening::cubic_spline;
  // Gas: dt <= c_orbit / sqrt(max_k |a_k| / r_k). For a Newtonian pull that is c_orbit / Omega_K
  // (2 pi / c_orbit steps per orbit whatever h is: a cold disc's force criterion sqrt(h / |a|)
  // alone allows (h/R)^(1/2) / Omega, too long once h/R > c_orbit^2), and within a softened core it
  // is the core's free-fall time. Price et al. (2018, PASA 35, e031, eq. 76) use C_force = 0.25.
  double c_orbit = 0.25;
  // Point masses: dt <= c_point_mass min_{k != l} sqrt(r_kl / |a_k - a_l|), i.e. c_point_mass /
  // Omega of their relative orbit: 63 steps per circular binary orbit at 0.1, for which the
  // leapfrog's energy error stays ~1e-4 (two-body tests in point_mass_gravity_test.cpp).
  double c_point_mass = 0.1;
};

// Acceleration on a unit test mass at x from point mass k; `g_over_r` receives |a| / r.
template <int D>
Vec<D> point_mass_pull(const PointMassSet<D>& pm, std::size_t k, const Vec<D>& x, Softening s, double* g_over_r = nullptr) {
  const Vec<D> d = x - pm.pos[k];
  const SoftenedPull f = softened_pull(s, d.norm(), pm.softening[k]);
  if (g_over_r) *g_over_r = pm.mass[k] * f.g_over_r;
  return -(pm.mass[k] * f.g_over_r) * d;
}

// Checks a set of point masses before a run: positive finite masses, non-negative radii, no point
// mass inside another's accretion radius. Throws InputError naming the point mass.
template <int D>
void validate_point_masses(const PointMassSet<D>& pm, const Box<D>& box) {
  for (std::size_t k = 0; k < pm.size(); ++k) {
    const std::string who = "point mass " + std::to_string(k) + " (id " + std::to_string(pm.id[k]) + ")";
    if (!(pm.mass[k] > 0.0) || !std::isfinite(pm.mass[k])) throw InputError(who + ": mass must be finite and > 0");
    if (!pm.pos[k].allFinite() || !pm.vel[k].allFinite()) throw InputError(who + ": non-finite position or velocity");
    if (!(pm.softening[k] >= 0.0) || !std::isfinite(pm.softening[k]))
      throw InputError(who + ": softening length must be finite and >= 0");
    if (!(pm.r_acc[k] >= 0.0) || !std::isfinite(pm.r_acc[k]))
      throw InputError(who + ": accretion radius must be finite and >= 0");
    if (!(pm.r_acc_inner[k] >= 0.0 && pm.r_acc_inner[k] <= pm.r_acc[k]))
      throw InputError(who + ": inner accretion radius must be in [0, accretion radius]");
    for (std::size_t l = 0; l < pm.size(); ++l) {
      if (l == k) continue;
      const double r = (pm.pos[l] - pm.pos[k]).norm();
      if (r < pm.r_acc[k])
        throw InputError("point mass " + std::to_string(l) + " starts inside the accretion radius of point mass " +
                         std::to_string(k) + " (separation " + std::to_string(r) + " < " + std::to_string(pm.r_acc[k]) + ")");
    }
  }
  for (int a = 0; a < D; ++a)
    if (box.periodic[a] && !pm.empty())
      throw InputError("point masses need an open box: periodic images of their pull are not summed (axis " +
                       std::to_string(a) + " is periodic)");
}

// Adds the pull of every point mass to acc (and to acc_ext, the part kept so a kick can be
// mirrored exactly) of the `active` gas particles, and lowers (*dt_out)[i] to the orbital
// criterion and to the force criterion c_force sqrt(h / |a|) of the total acceleration (Price et
// al. 2018 eq. 73 counts every force; the hydro pass saw only its own). In a disc the latter is
// c_force (h/R)^(1/2) / Omega, the finer of the two once h/R < (c_orbit / c_force)^2: with the
// orbital criterion alone a cold 2D disc (h/R 0.04) rang at +-15% in Sigma from the leapfrog's
// eccentricity at Omega dt = 0.25. Returns the smallest criterion over them.
template <int D>
double add_point_mass_gravity(ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g,
                              const std::vector<int>& active, std::vector<double>* dt_out, double c_force = 0.25,
                              double pull_factor = 1.0) {
  const int n = static_cast<int>(active.size());
  const std::size_t K = pm.size();
  double dt_min = INFINITY;
  if (n == 0) return dt_min;
#pragma omp parallel for schedule(static) reduction(min : dt_min) if (n > kParallelThreshold)
  for (int a = 0; a < n; ++a) {
    const int i = active[a];
    if (p.fixed[i]) continue;
    Vec<D> ext = Vec<D>::Zero();
    double g_over_r_max = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      double gr = 0.0;
      ext += point_mass_pull(pm, k, p.pos[i], g.softening, &gr);
      g_over_r_max = std::max(g_over_r_max, gr);
    }
    ext *= pull_factor;  // 1 but under the test-only defect point_mass_pull
    p.acc[i] += ext;
    p.acc_ext[i] = ext;
    double dt = g_over_r_max > 0.0 ? g.c_orbit / std::sqrt(g_over_r_max) : INFINITY;
    const double acc_total = p.acc[i].norm();
    if (acc_total > 0.0) dt = std::min(dt, c_force * std::sqrt(p.h[i] / acc_total));
    if (dt_out) (*dt_out)[i] = std::min((*dt_out)[i], dt);
    dt_min = std::min(dt_min, dt);
  }
  return dt_min;
}

// After particles changed (APR children, merged particles, moved by relaxation): their inherited
// acc_ext belongs to another position; replace it by the pull at their own, in acc as well.
template <int D>
void refresh_point_mass_gravity(ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g,
                                const std::vector<int>& which) {
  for (int i : which) {
    if (p.fixed[i]) continue;
    Vec<D> ext = Vec<D>::Zero();
    for (std::size_t k = 0; k < pm.size(); ++k) ext += point_mass_pull(pm, k, p.pos[i], g.softening);
    p.acc[i] += ext - p.acc_ext[i];
    p.acc_ext[i] = ext;
  }
}

// The back-reaction of a gas kick: gas particle i kicked by half(i) * acc_i gives each mobile point
// mass k the opposite impulse, dv_k = half(i) m_i g_ik (x_i - x_k) (the pull of k on i, times
// -m_i / M_k, with M_k cancelled). Summed in fixed chunks of `which`, so the bits do not depend on
// the thread count. With `kicks`, the summed impulses are written there (one per point mass, zero
// for none) instead of added to the velocities: a process's share, to be summed over processes.
template <int D, class Half>
void mirror_gas_kicks(const ParticleSet<D>& p, PointMassSet<D>& pm, const GravityConfig& g,
                      const std::vector<int>& which, Half&& half, std::vector<Vec<D>>* kicks = nullptr) {
  const std::size_t K = pm.size();
  constexpr int kChunk = 1024;
  const int n = static_cast<int>(which.size());
  if (kicks) kicks->assign(K, Vec<D>::Zero());
  if (n == 0) return;
  const int n_chunks = (n + kChunk - 1) / kChunk;
  std::vector<Vec<D>> part(static_cast<std::size_t>(n_chunks) * K, Vec<D>::Zero());
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
  for (int c = 0; c < n_chunks; ++c) {
    for (int a = c * kChunk; a < std::min(n, (c + 1) * kChunk); ++a) {
      const int i = which[a];
      if (p.fixed[i]) continue;
      const double w = half(i) * p.mass[i];
      for (std::size_t k = 0; k < K; ++k) {
        if (pm.fixed[k]) continue;
        const Vec<D> d = p.pos[i] - pm.pos[k];
        part[c * K + k] += (w * softened_pull(g.softening, d.norm(), pm.softening[k]).g_over_r) * d;
      }
    }
  }
  for (int c = 0; c < n_chunks; ++c)
    for (std::size_t k = 0; k < K; ++k) (kicks ? (*kicks)[k] : pm.vel[k]) += part[c * K + k];
}

// Point mass <-> point mass accelerations by direct summation (softening: the larger of the two
// lengths, so the pair force is symmetric), written to pm.acc. Returns the timestep criterion of
// their orbits (c_point_mass / Omega of the tightest pair), INFINITY for fewer than two.
// `mutual_factor` is 1 but under the test-only defect point_mass_mutual.
template <int D>
double point_mass_accelerations(PointMassSet<D>& pm, const GravityConfig& g, double mutual_factor = 1.0) {
  const std::size_t K = pm.size();
  double omega2_max = 0.0;
  for (std::size_t k = 0; k < K; ++k) pm.acc[k].setZero();
  for (std::size_t k = 0; k < K; ++k)
    for (std::size_t l = k + 1; l < K; ++l) {
      if (pm.fixed[k] && pm.fixed[l]) continue;
      const Vec<D> d = pm.pos[k] - pm.pos[l];
      const double f =
          mutual_factor * softened_pull(g.softening, d.norm(), std::max(pm.softening[k], pm.softening[l])).g_over_r;
      if (!pm.fixed[k]) pm.acc[k] -= (pm.mass[l] * f) * d;
      if (!pm.fixed[l]) pm.acc[l] += (pm.mass[k] * f) * d;
      omega2_max = std::max(omega2_max, (pm.mass[k] + pm.mass[l]) * f);
    }
  return omega2_max > 0.0 ? g.c_point_mass / std::sqrt(omega2_max) : INFINITY;
}

// Gravitational potential energy of gas in the point masses' field plus that of the mobile point
// masses among themselves (pairs of fixed ones are a constant and left out), summed in index order:
// the gas's terms, then the pairs' (add_point_mass_pair_energy), into one compensated sum.
template <int D>
void add_gas_potential_energy(const ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g,
                              CompensatedSum& e) {
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t k = 0; k < pm.size(); ++k)
      e.add(p.mass[i] * pm.mass[k] *
            softened_pull(g.softening, (p.pos[i] - pm.pos[k]).norm(), pm.softening[k]).phi);
}

template <int D>
void add_point_mass_pair_energy(const PointMassSet<D>& pm, const GravityConfig& g, CompensatedSum& e) {
  for (std::size_t k = 0; k < pm.size(); ++k)
    for (std::size_t l = k + 1; l < pm.size(); ++l) {
      if (pm.fixed[k] && pm.fixed[l]) continue;
      const double eps = std::max(pm.softening[k], pm.softening[l]);
      e.add(pm.mass[k] * pm.mass[l] * softened_pull(g.softening, (pm.pos[k] - pm.pos[l]).norm(), eps).phi);
    }
}

template <int D>
double point_mass_potential_energy(const ParticleSet<D>& p, const PointMassSet<D>& pm, const GravityConfig& g) {
  CompensatedSum e;
  add_gas_potential_energy(p, pm, g, e);
  add_point_mass_pair_energy(pm, g, e);
  return e.value();
}

}  // namespace aprsph
