// Sedov-Taylor point blast in 3D (Sedov 1959; closed form of Kamm & Timmes 2007 in
// reference/analytic/sedov.hpp): energy E deposited in the central particles of a uniform cold gas
// drives a spherical shock, r_s = xi0 (E t^2 / rho)^(1/5). It is the test of individual timesteps:
// the hot centre's Courant step is orders of magnitude shorter than the ambient gas', and without
// the timestep limiter (Saitoh & Makino 2009) the shock runs into particles sleeping on long
// steps and is missed or spread. SPH is known to smooth the density peak (rho_2 = 4 rho0) over
// a few h and to let the shock lag slightly. Setup as Phantom's (Price et al. 2018, PASA 35,
// e031, sec. 5.1.4): cubic lattice in a periodic box, near-zero ambient pressure, the energy
// spread with a kernel-weighted profile over the central particles.
#include <algorithm>
#include <cmath>

#include "reference/analytic/sedov.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/problem.hpp"
#include "verification/setup/alpha_start.hpp"
#include "verification/setup/lattice.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  p.declare("nx", 32L, "particles per side of the unit box", ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("energy", 1.0, "blast energy", ParamSet::greater_than(0.0));
  p.declare("rho0", 1.0, "ambient density", ParamSet::greater_than(0.0));
  p.declare("p_ambient", 1e-6, "ambient pressure (near zero: the similarity solution assumes cold gas)",
            ParamSet::greater_than(0.0));
  p.declare("deposit_h", 1.5, "radius of the kernel-weighted energy deposit, in lattice spacings",
            ParamSet::greater_than(0.0));
  declare_alpha_start(p);
  p.set_default("dim", 3L);
  p.set_default("gamma", 5.0 / 3.0);
  p.set_default("t_end", 0.04);
  p.set_default("n_snapshots", 0L);
  p.set_default("individual_timesteps", true);  // the centre's steps are ~100x shorter than the ambient
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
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

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const reference::SedovSolution exact(D, ps.real("gamma"), ps.real("energy"), ps.real("rho0"));
  const double t = sim.time, r_s = exact.shock_radius(t);
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  // Radial density profile in shells of half a lattice spacing; the shock sits at its peak.
  const double dr = 0.5 / ps.integer("nx");
  const int nbins = static_cast<int>(0.5 / dr);
  std::vector<double> sum(nbins, 0.0), cnt(nbins, 0.0);
  std::vector<double> rho(n), rho_ref(n);
  std::vector<char> mask(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.pos[i].norm();
    rho[i] = p.rho[i];
    rho_ref[i] = exact.sample(r, t).rho;
    mask[i] = r < 1.25 * r_s;
    const int b = static_cast<int>(r / dr);
    if (b < nbins) sum[b] += p.rho[i], cnt[b] += 1.0;
  }
  int peak = 0;
  for (int b = 0; b < nbins; ++b)
    if (cnt[b] > 0 && sum[b] / cnt[b] > (cnt[peak] > 0 ? sum[peak] / cnt[peak] : 0.0)) peak = b;
  const double r_peak = (peak + 0.5) * dr;
  Measurement m;
  m.metrics["shock_radius"] = r_peak;
  m.metrics["shock_radius_exact"] = r_s;
  m.metrics["shock_radius_error"] = std::abs(r_peak / r_s - 1.0);
  m.metrics["rho_peak"] = cnt[peak] > 0 ? sum[peak] / cnt[peak] : 0.0;
  m.metrics["rho_l1"] = error_norms(rho, rho_ref, mask).l1;
  m.datasets["ReferenceDensity"] = rho_ref;
  return m;
}

RunSpec run(const std::string& label, long nx, std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"nx=" + std::to_string(nx)};
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, label.substr(label.find('_') + 1), static_cast<double>(nx), o};
}

std::vector<RunSpec> runs(Tier t) {
  switch (t) {
    case Tier::smoke: return {run("n24_individual", 24)};
    case Tier::standard:
      return {run("n24_individual", 24), run("n24_global", 24, {"individual_timesteps=false"}),
              run("n24_nolimiter", 24, {"timestep_limiter=false"}), run("n32_individual", 32)};
    case Tier::full:
      return {run("n24_individual", 24), run("n24_global", 24, {"individual_timesteps=false"}),
              run("n24_nolimiter", 24, {"timestep_limiter=false"}), run("n32_individual", 32),
              run("n64_individual", 64)};
  }
  return {};
}

}  // namespace

APRSPH_PROBLEM(sedov_blast) {
  Problem p;
  p.name = "sedov_blast";
  p.summary = "3D Sedov-Taylor blast against the similarity solution (individual timesteps, limiter)";
  p.dims = {3};
  p.declare = declare;
  p.particle_estimate = [](const ParamSet& ps, int dim) { return std::pow(static_cast<double>(ps.integer("nx")), dim); };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::vector<Tier> st{Tier::standard, Tier::full};
  // The shock radius (measured 1.6e-2 from r_s with individual steps and the limiter, the same
  // shell with global steps, 0.115 without the limiter) is reported but not gated: at 24 per side
  // no injected defect moves the peak out of its dx/2 shell.
  p.checks = {
      {"rho_l1_n24", "rho_l1", "n24_individual", CheckKind::near_baseline, 0.017, 0.43666, all,
       "L1 density error within 1.25 r_s against the similarity profile at t = 0.04: measured 0.43666 (global "
       "steps 0.4360, 0.16% apart; deterministic run); a regression gate within 1.7% of it, both ways (an upper "
       "bound at +1.9% caught the defects below by 1.01x only); a 5% kernel-gradient error gives 0.4506 "
       "(+3.2%), a dropped grad-h term 0.4485 (+2.7%)",
       {"kernel_norm", "drop_grad_h"}},
      {"energy_n24", "energy_drift_max", "n24_individual", CheckKind::conservation_bound, 8e-4, 0.0, all,
       "individual timesteps do not conserve energy to round-off (kicks of different length): largest over the run 3.1e-4 "
       "with the limiter (global steps 1.25e-3 over 40 steps; 0.38 without the limiter); a dropped grad-h term "
       "gives 1.2e-3",
       {"drop_grad_h"}},
      invariant_check("bins", "n24_individual", all,
                      "what the limiter promises (Saitoh & Makino 2009), audited after every pass at every substep on "
                      "up to 256 particles starting a step: each neighbour within 2 bins (factor 4), a sleeping one "
                      "no more than 2 shallower: 0 violations; a limiter allowing one bin more (which moves the "
                      "density error in its 9th digit only) breaks it at the first substep",
                      {"limiter_slack"}),
  };
  return p;
}
