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

#include "verification/problem.hpp"
#include "verification/setup/sedov_scene.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_sedov_params(p, 32);
  p.set_default("dim", 3L);
  p.set_default("t_end", 0.04);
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
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup_sedov(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int) { return sedov_profile_metrics(ps, sim); });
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
