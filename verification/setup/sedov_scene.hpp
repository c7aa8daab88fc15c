// The Sedov-Taylor point blast's scene, shared by sedov_blast and blast_through_zone: a cubic
// lattice of cold gas in the periodic box [-1/2, 1/2]^dim, energy E deposited about the origin with
// a kernel-weighted profile (as Phantom's set-up, Price et al. 2018, PASA 35, e031, sec. 5.1.4), and
// the radial shell profile whose peak marks the shock.
#pragma once
#include <cmath>
#include <functional>
#include <vector>

#include "reference/analytic/sedov.hpp"
#include "solver/driver/simulation.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/problem.hpp"
#include "verification/setup/alpha_start.hpp"
#include "verification/setup/lattice.hpp"

namespace aprsph::verification {

inline void declare_sedov_params(ParamSet& p, long nx) {
  p.declare("nx", nx, "particles per side of the unit box", ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("energy", 1.0, "blast energy", ParamSet::greater_than(0.0));
  p.declare("rho0", 1.0, "ambient density", ParamSet::greater_than(0.0));
  p.declare("p_ambient", 1e-6, "ambient pressure (near zero: the similarity solution assumes cold gas)",
            ParamSet::greater_than(0.0));
  p.declare("deposit_h", 1.5, "radius of the kernel-weighted energy deposit, in lattice spacings",
            ParamSet::greater_than(0.0));
  declare_alpha_start(p);
  p.set_default("gamma", 5.0 / 3.0);
  p.set_default("n_snapshots", 0L);
  p.set_default("individual_timesteps", true);  // the centre's steps are ~100x shorter than the ambient
}

template <int D>
void setup_sedov(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const long nx = ps.integer("nx");
  const double dx = 1.0 / nx, rho0 = ps.real("rho0"), gamma = ps.real("gamma");
  sim.box.lo = Vec<D>::Constant(-0.5);
  sim.box.hi = Vec<D>::Constant(0.5);
  sim.box.periodic.fill(true);
  if (!fresh) return;
  std::array<int, D> n;
  n.fill(static_cast<int>(nx));
  const double m = rho0 * std::pow(dx, D);
  const double u_amb = ps.real("p_ambient") / ((gamma - 1.0) * rho0);
  const double h = sim.hydro.h_fact * dx;
  const double alpha0 = alpha_start(ps, sim.hydro);
  lattice_points<D>(sim.box.lo, n, regular_spacing<D>(dx, false), false, [&](const Vec<D>& x) {
    sim.particles.append(x, Vec<D>::Zero(), m, h, u_amb);
    sim.particles.alpha.back() = alpha0;
  });
  // Kernel-weighted deposit (cubic-spline shape in r / r_dep), normalised so sum m u = E exactly.
  const double r_dep = ps.real("deposit_h") * dx * 2.0;
  std::vector<double> w(sim.particles.size(), 0.0);
  double wsum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double q = 2.0 * sim.particles.pos[i].norm() / r_dep;
    w[i] = q < 1.0 ? 1.0 - 1.5 * q * q + 0.75 * q * q * q : q < 2.0 ? 0.25 * std::pow(2.0 - q, 3) : 0.0;
    wsum += m * w[i];
  }
  for (std::size_t i = 0; i < w.size(); ++i) sim.particles.u[i] += ps.real("energy") * w[i] / wsum;
}

// Mean density in shells of width dr about the origin, over the particles `use` accepts.
struct ShellProfile {
  double dr = 0.0;
  std::vector<double> sum, count;

  template <int D>
  ShellProfile(const ParticleSet<D>& p, double dr_, double r_max, const std::function<bool(std::size_t)>& use)
      : dr(dr_), sum(static_cast<std::size_t>(r_max / dr_), 0.0), count(sum.size(), 0.0) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!use(i)) continue;
      const auto b = static_cast<std::size_t>(p.pos[i].norm() / dr);
      if (b < sum.size()) sum[b] += p.rho[i], count[b] += 1.0;
    }
  }
  double mean(std::size_t b) const { return count[b] > 0 ? sum[b] / count[b] : 0.0; }
  // The shell of the highest mean density (the shock) among those holding at least min_count.
  std::size_t peak(double min_count = 1.0) const {
    std::size_t best = 0;
    for (std::size_t b = 0; b < sum.size(); ++b)
      if (count[b] >= min_count && mean(b) > mean(best)) best = b;
    return best;
  }
  double radius(std::size_t b) const { return (static_cast<double>(b) + 0.5) * dr; }
  // The mean interpolated linearly between shell centres at radius r; NaN where either shell is empty.
  double at(double r) const {
    const double s = r / dr - 0.5;
    const auto b = static_cast<std::size_t>(std::max(0.0, std::floor(s)));
    if (b + 1 >= sum.size()) return std::nan("");
    const double f = std::clamp(s - static_cast<double>(b), 0.0, 1.0);
    if (count[b] == 0 || count[b + 1] == 0) return std::nan("");
    return (1.0 - f) * mean(b) + f * mean(b + 1);
  }
};

// The blast against the similarity solution at the present time: the shock radius from the peak of
// the shell-mean density (shells of half a lattice spacing), the peak's density, and the L1 density
// error within 1.25 r_s, with the reference density as a snapshot dataset.
template <int D>
Measurement sedov_profile_metrics(const ParamSet& ps, const Simulation<D>& sim) {
  const reference::SedovSolution exact(D, ps.real("gamma"), ps.real("energy"), ps.real("rho0"));
  const double t = sim.time, r_s = exact.shock_radius(t);
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  std::vector<double> rho(n), rho_ref(n);
  std::vector<char> mask(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.pos[i].norm();
    rho[i] = p.rho[i];
    rho_ref[i] = exact.sample(r, t).rho;
    mask[i] = r < 1.25 * r_s;
  }
  const ShellProfile shells(p, 0.5 / ps.integer("nx"), 0.5, [](std::size_t) { return true; });
  const std::size_t peak = shells.peak();
  const double r_peak = shells.radius(peak);
  Measurement m;
  m.metrics["shock_radius"] = r_peak;
  m.metrics["shock_radius_exact"] = r_s;
  m.metrics["shock_radius_error"] = std::abs(r_peak / r_s - 1.0);
  m.metrics["rho_peak"] = shells.mean(peak);
  m.metrics["rho_l1"] = error_norms(rho, rho_ref, mask).l1;
  m.datasets["ReferenceDensity"] = rho_ref;
  return m;
}

}  // namespace aprsph::verification
