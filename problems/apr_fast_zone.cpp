// A refinement zone moving at Mach 10 and Mach 30 through uniform gas at rest: apr_sweep's scene
// (setup/apr_gas_box.hpp) taken to the speeds of a zone following a fast perturber or a kicked
// star. Every particle the zone passes is split on entry and merged behind it within a few steps,
// at a rate of |v_zone| / r_nn particles per unit time per particle across the zone's section, so
// this is where the conservation of each split and merge is tested at the highest event rate, and
// where the noise they leave in the wake grows. Nothing in the timestep follows the zone: at Mach 30
// it crosses six lattice spacings per step in 2D (nx 32), so particles are split after they are well
// inside it; the runs here measure what that costs. Global steps for the round-off gates; the 2D run
// with the default individual steps is reported beside them (momentum at 8e-6 of M c_s: see the
// quiet-refinement issue).
#include "verification/problem.hpp"
#include "verification/setup/apr_gas_box.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_gas_box(p);
  declare_apr_params(p, 1, 0.1, 0.2);
  p.set_default("apr.shell_width", 0.05);
  p.set_default("apr.velocity_x", 30.0);
  p.set_default("t_end", 0.02);  // the zone travels 0.6, from x = 0.2 to 0.8
}

RunSpec run(const std::string& label, long dim, long nx, double mach, bool global, const std::string& variant) {
  std::vector<std::string> o{"dim=" + std::to_string(dim), "nx=" + std::to_string(nx), "apr.levels=1",
                             "apr.velocity_x=" + std::to_string(mach), "t_end=" + std::to_string(0.6 / mach)};
  if (global) o.push_back("individual_timesteps=false");
  return {label, variant, mach, o};
}

std::vector<RunSpec> runs(Tier t) {
  std::vector<RunSpec> v{run("d1_m10", 1, 128, 10.0, true, "apr_1d"), run("d1_m30", 1, 128, 30.0, true, "apr_1d"),
                         run("d2_m10", 2, 32, 10.0, true, "apr_2d"), run("d2_m30", 2, 32, 30.0, true, "apr_2d"),
                         run("d2_m30_its", 2, 32, 30.0, false, "apr_2d_individual"),
                         run("d3_m30", 3, 16, 30.0, true, "apr_3d")};
  if (t != Tier::smoke) v.push_back(run("d3_m10", 3, 16, 10.0, true, "apr_3d"));
  return v;
}

}  // namespace

APRSPH_PROBLEM(apr_fast_zone) {
  Problem p;
  p.name = "apr_fast_zone";
  p.summary = "APR zone crossing gas at rest at Mach 10 and 30: conservation at the highest split/merge rate, wake noise";
  p.declare = declare;
  // 3D: a 32^3 lattice (as apr_sweep); 64^3 is `--set nx=64` away.
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("nx", 32L);
  };
  bind_gas_box(p);
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string asym = "apr_asymmetric_split", noheat = "apr_merge_no_energy_fix", sym = "break_symmetry",
                    tree = "apr_merge_tree_only";
  // Regression gates are at ~1.3x the measured values (deterministic runs: the same bits with any
  // thread count); the conservation gates are round-off bounds.
  p.checks = {
      {"ledger_energy_d1_m30", "ledger_energy", "d1_m30", CheckKind::conservation_bound, 1e-13, 0.0, st,
       "101 splits and their merges at Mach 30 change kinetic + thermal only by round-off (the merge heats by "
       "mu/2 |dv|^2): measured 1.2e-16; without that heat 5.6e-4",
       {noheat}},
      {"ledger_energy_d2_m10", "ledger_energy", "d2_m10", CheckKind::conservation_bound, 1e-13, 0.0, st,
       "2D at Mach 10: measured 2.0e-16; without the merge's heat 1.4e-7", {noheat}},
      {"momentum_d1_m30", "momentum_drift_max", "d1_m30", CheckKind::conservation_bound, 1e-12, 0.0, st,
       "momentum through the run with global steps, largest over it: measured 3.8e-17 of M c_s; an asymmetric "
       "pair force gives 2.2e-4",
       {sym}},
      {"momentum_d2_m30", "momentum_drift_max", "d2_m30", CheckKind::conservation_bound, 1e-12, 0.0, st,
       "2D at Mach 30: measured 2.1e-18; an asymmetric pair force gives 2.0e-7", {sym}},
      {"com_d1_m30", "com_drift", "d1_m30", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "zero momentum and symmetric children keep the centre of mass: measured 7e-15 spacings; an asymmetric "
       "split gives 0.16, an asymmetric force 2.0e-4",
       {asym, sym}},
      {"com_d3_m30", "com_drift", "d3_m30", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "3D at Mach 30: measured 6e-15 spacings; an asymmetric split gives 4.1e-5", {asym}},
      {"energy_d1_m30", "energy_drift_max", "d1_m30", CheckKind::conservation_bound, 1.8e-4, 0.0, st,
       "total energy, largest over the run: measured 1.39e-4 (Mach 10: 8.1e-5; the children's leapfrog error "
       "grows with the event rate), bound 1.3x; an asymmetric split gives 9.4e-4, the merge without its heat "
       "4.2e-4",
       {asym, noheat}},
      {"v_noise_d1_m30", "v_noise", "d1_m30", CheckKind::below, 0.037, 0.0, st,
       "peak rms speed / c_s in the wake: measured 2.96% at Mach 30, 2.10% at 10, against 0.95% at Mach 2 "
       "(apr_sweep): the noise grows with the zone's speed; bound 1.25x; an asymmetric split gives 10.5%",
       {asym}},
      {"background_d2_m30", "background_max", "d2_m30", CheckKind::below, 0.058, 0.0, st,
       "largest |drho/rho| away from the boundary (the wake): measured 4.6%, bound 1.26x; the kd-tree merge "
       "alone gives 13.9%",
       {tree}},
      {"blip_max_d2_m10", "blip_max", "d2_m10", CheckKind::below, 0.027, 0.0, st,
       "peak |drho/rho| within 2h of the moving boundary at Mach 10: measured 2.08%, bound 1.3x; an "
       "asymmetric split gives 12.1%",
       {asym}},
      {"blip_max_d3_m30", "blip_max", "d3_m30", CheckKind::below, 0.0046, 0.0, st,
       "3D at Mach 30: measured 0.35% (the zone crosses the 16^3 lattice in two steps), bound 1.3x; an "
       "asymmetric split gives 10.4%",
       {asym}},
  };
  return p;
}
