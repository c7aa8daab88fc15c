// A refinement zone sweeping through a uniform gas at rest at Mach 0.1 and Mach 2, so particles are
// split on entry and merged on exit many times (Nealon & Price 2025, sec. 2.3: the merge boundary
// is fuzzy by ~10% of h). Metrics: the blip about the moving boundary, the noise left in the wake
// (background), velocity noise, conservation per split/merge event and over the run (the merge
// heats by mu/2 |dv|^2 so kinetic + thermal is exact), and the particle-count balance against the
// zone geometry (every pair left behind must be merged back).
#include "verification/problem.hpp"
#include "verification/setup/apr_gas_box.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_gas_box(p);
  declare_apr_params(p, 1, 0.1, 0.2);
  p.set_default("apr.shell_width", 0.05);
  p.set_default("apr.velocity_x", 2.0);
  p.set_default("t_end", 0.3);
}

// The zone starts at x = 0.2 and travels to 0.8 (Mach 2, t = 0.3) or to 0.5 (Mach 0.1, t = 3).
RunSpec run(const std::string& label, long dim, long nx, long levels, double mach, const std::string& variant = "apr",
            std::vector<std::string> extra = {}) {
  const double t_end = mach >= 1.0 ? 0.6 / mach : 0.3 / mach;
  std::vector<std::string> o{"dim=" + std::to_string(dim), "nx=" + std::to_string(nx),
                             "apr.levels=" + std::to_string(levels), "apr.velocity_x=" + std::to_string(mach),
                             "t_end=" + std::to_string(t_end)};
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, variant, static_cast<double>(nx), o};
}

std::vector<RunSpec> runs(Tier t) {
  // Runs with round-off conservation checks, and the three-level run whose energy bound was set with
  // global steps, take global steps; d1_l1_m01_its repeats d1_l1_m01 with the default individual ones
  // (reported, not gated: its momentum drift, 1.6e-5 of sum m (|v| + c_s), is the multi-rate
  // kick's error where children relax on shorter steps than their neighbours; the 2D and 3D
  // individual-step runs gate theirs).
  const std::vector<std::string> global{"individual_timesteps=false"};
  std::vector<RunSpec> v{run("d1_l1_m2", 1, 128, 1, 2.0, "apr", global), run("d1_l1_m01", 1, 128, 1, 0.1, "apr", global),
                         run("d1_l1_m01_its", 1, 128, 1, 0.1, "apr_individual"), run("d1_l3_m2", 1, 64, 3, 2.0, "apr", global),
                         run("d2_l1_m2", 2, 32, 1, 2.0, "apr", global), run("d2_l1_m01", 2, 32, 1, 0.1),
                         run("d3_l1_m2", 3, 16, 1, 2.0), run("d3_l1_m01", 3, 16, 1, 0.1)};
  if (t != Tier::full) return v;
  for (const double b : {0.0, 0.01, 0.03}) {
    const std::string name = "buffer_" + std::to_string(static_cast<int>(b * 1000));
    v.push_back(run("remedy_" + name + "_d1_m01", 1, 128, 1, 0.1, "remedy_" + name, {"apr.buffer=" + std::to_string(b)}));
  }
  v.push_back(run("remedy_plain_d1_m01", 1, 128, 1, 0.1, "remedy_plain",
                  {"apr.buffer=0", "apr.split_h_factor=0.2", "apr.split_nn_factor=0.35"}));
  // The merge without the sibling pass (the kd-tree pairs every candidate), for the remedy table.
  v.push_back(run("remedy_tree_merge_d2_m2", 2, 32, 1, 2.0, "remedy_tree_merge",
                  {"individual_timesteps=false", "apr.merge_siblings=false"}));
  v.push_back(run("remedy_tree_merge_d3_m2", 3, 16, 1, 2.0, "remedy_tree_merge", {"apr.merge_siblings=false"}));
  return v;
}

}  // namespace

APRSPH_PROBLEM(apr_sweep) {
  Problem p;
  p.name = "apr_sweep";
  p.summary = "APR zone sweeping through gas at rest at Mach 0.1 and 2: split on entry, merge on exit";
  p.declare = declare;
  // 3D: a 32^3 lattice; the 64^3 of 1D/2D (2.6e5 particles, ~20x the cost) is `--set nx=64` away.
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("nx", 32L);
  };
  bind_gas_box(p);
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string asym = "apr_asymmetric_split", noheat = "apr_merge_no_energy_fix", sym = "break_symmetry",
                    tree = "apr_merge_tree_only", nested = "apr_nested_ramp_off";
  p.checks = {
      {"ledger_energy_d1_m2", "ledger_energy", "d1_l1_m2", CheckKind::conservation_bound, 1e-13, 0.0, st,
       "the merge heats by mu/2 |dv|^2, so splits and merges change kinetic + thermal only by round-off: "
       "measured 8.2e-16; without the fix 3.3e-5",
       {noheat}},
      {"ledger_energy_d2_m2", "ledger_energy", "d2_l1_m2", CheckKind::conservation_bound, 1e-13, 0.0, st,
       "2D: measured 1.2e-16; without the fix 1.4e-4", {noheat}},
      {"energy_d1_m2", "energy_drift_max", "d1_l1_m2", CheckKind::conservation_bound, 1.2e-4, 0.0, st,
       "total energy over the run (leapfrog error of the split children at Mach 2): measured 6.5e-5 (6.8e-4 "
       "with number-density h, 2.05e-3 with mass-based h alone); bound 1.83x; an asymmetric split gives "
       "4.9e-4 (the merge fix is below this drift; the ledger checks catch it)",
       {asym}},
      {"energy_d1_l3_m2", "energy_drift_max", "d1_l3_m2", CheckKind::conservation_bound, 3.2e-4, 0.0, st,
       "three levels at Mach 2 (children h/8 in 1D), the h ramp through every shell: largest over the run "
       "2.12e-4, bound 1.5x; the shells unramped (mass h) "
       "give 1.46e-3, an asymmetric split 7.9e-4",
       {asym, nested}},
      {"rho_dev_max_d1_l3_m2", "rho_dev_max", "d1_l3_m2", CheckKind::below, 0.071, 0.0, st,
       "three levels at Mach 2, worst particle anywhere at any step: measured 5.49%, at a boundary, with the h "
       "ramp through every shell; bound 1.29x; the shells unramped (mass h) "
       "give 15.7%, an asymmetric split 20.8%",
       {asym, nested}},
      {"v_noise_d1_m2", "v_noise", "d1_l1_m2", CheckKind::below, 0.0125, 0.0, st,
       "peak rms speed / c_s left by a Mach-2 sweep: measured 0.95% with the defaults, up from 0.76% with "
       "the previous relaxation limit 0.1, which let the lone pairs at the leading edge relax their "
       "separation (0.54% at limit 0.1 with the translation; 0.97% without relaxation, 2.04% with "
       "number-density h, 8.2% with mass-based h alone); bound 1.32x; an asymmetric split gives 2.11%",
       {asym}},
      {"momentum_d1_m01", "momentum_drift_max", "d1_l1_m01", CheckKind::conservation_bound, 1e-12, 0.0, st,
       "issue target 1e-12 relative: measured 9.9e-17; an asymmetric pair force gives 1.4e-2", {sym}},
      {"momentum_d2_m2", "momentum_drift_max", "d2_l1_m2", CheckKind::conservation_bound, 1e-12, 0.0, st,
       "2D Mach 2: measured 1.1e-18; an asymmetric pair force gives 4.9e-4", {sym}},
      {"momentum_d2_m01_its", "momentum_drift_max", "d2_l1_m01", CheckKind::below, 2.5e-6, 0.0, st,
       "individual steps to t = 3: splits wait until the particles they interact with start a step, and the "
       "forces about the new particles are evaluated again (measured 8.2e-7; unsynchronised events 5.7e-6, "
       "the first-order loss of kicking a pair with old and new forces over unequal steps); what is left is the "
       "multi-rate kick's third-order error, which moved 3x across variants of the refresh, so the bound is 3x",
       {"apr_unsynchronised"}},
      {"momentum_d3_m2_its", "momentum_drift_max", "d3_l1_m2", CheckKind::below, 2.4e-7, 0.0, st,
       "3D Mach 2, individual steps: measured 7.8e-8 (7.7e-8 to 8.0e-8 across the refresh's variants), bound 3x; "
       "unsynchronised events 2.45e-6",
       {"apr_unsynchronised"}},
      {"com_d1_m2", "com_drift", "d1_l1_m2", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "zero momentum and symmetric children keep the centre of mass: measured 7e-15 spacings; asymmetric "
       "split 0.14, asymmetric force 0.22",
       {asym, sym}},
      {"com_d2_m2", "com_drift", "d2_l1_m2", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "2D: measured 4e-15; asymmetric split 1.9e-2, asymmetric force 1.7e-3", {asym, sym}},
      {"blip_max_d2_m2", "blip_max", "d2_l1_m2", CheckKind::below, 0.040, 0.0, st,
       "2D Mach 2, peak |drho/rho| within 2h of the boundary: measured 3.11% with siblings merged first "
       "(18.9% when the kd-tree pairs every candidate: non-siblings whose centre of mass fell a third of a "
       "spacing from another particle); bound 1.29x; an asymmetric split gives 10.8%",
       {tree, asym}},
      {"rho_dev_max_d2_m2", "rho_dev_max", "d2_l1_m2", CheckKind::below, 0.041, 0.0, st,
       "the same run's worst particle anywhere in the box at any sample, band or not: measured 3.15%, in "
       "the band (beyond it 3.13%), bound 1.3x; an asymmetric split or the kd-tree alone raise the band "
       "above it",
       {tree, asym}},
      {"v_noise_d2_m2", "v_noise", "d2_l1_m2", CheckKind::below, 0.0060, 0.0, st,
       "2D Mach 2, peak rms speed / c_s: measured 0.44% with siblings merged first (1.96% with the kd-tree "
       "alone); bound 1.35x; an asymmetric split gives 1.61%",
       {tree, asym}},
      {"blip_max_d2_m01", "blip_max", "d2_l1_m01", CheckKind::below, 0.026, 0.0, st,
       "2D Mach 0.1: measured 1.94% with siblings merged first (9.41% with the kd-tree alone); bound 1.34x; "
       "an asymmetric split gives 8.56%",
       {tree, asym}},
      {"rho_dev_max_d2_m01", "rho_dev_max", "d2_l1_m01", CheckKind::below, 0.026, 0.0, st,
       "worst particle anywhere: measured 1.98%, beyond the band (the band 1.94%), bound 1.31x",
       {tree, asym}},
      {"blip_max_d3_m2", "blip_max", "d3_l1_m2", CheckKind::below, 0.018, 0.0, st,
       "3D Mach 2: measured 1.36% with siblings merged first (10.2% with the kd-tree alone); bound 1.32x; "
       "an asymmetric split gives 11.3%",
       {tree, asym}},
      {"rho_dev_max_d3_m2", "rho_dev_max", "d3_l1_m2", CheckKind::below, 0.018, 0.0, st,
       "worst particle anywhere: measured 1.36%, in the band (beyond it 0.89%), bound 1.32x",
       {tree, asym}},
      {"v_noise_d3_m2", "v_noise", "d3_l1_m2", CheckKind::below, 0.0020, 0.0, st,
       "3D Mach 2, peak rms speed / c_s: measured 0.149% with siblings merged first (1.05% with the "
       "kd-tree alone); bound 1.34x; an asymmetric split gives 1.30%",
       {tree, asym}},
      {"blip_max_d3_m01", "blip_max", "d3_l1_m01", CheckKind::below, 0.010, 0.0, st,
       "3D Mach 0.1: the issue's 1%; measured 0.71% with siblings merged first (6.54% with the kd-tree "
       "alone); an asymmetric split gives 9.49%",
       {tree, asym}},
      {"rho_dev_max_d3_m01", "rho_dev_max", "d3_l1_m01", CheckKind::below, 0.010, 0.0, st,
       "worst particle anywhere: measured 0.71%, in the band (beyond it 0.26%); the issue's 1%",
       {tree, asym}},
      {"blip_max_d1_m01", "blip_max", "d1_l1_m01", CheckKind::below, 0.042, 0.0, st,
       "peak |drho/rho| within 2h of the moving boundary at Mach 0.1: measured 3.24% (3.10% with "
       "separation-only relaxation at limit 0.1, 8.38% with number-density h, 20.1% with mass-based h alone; "
       "regression gate 1.30x; the issue's 1% is not met); asymmetric split 16.3%",
       {asym}},
      {"rho_dev_max_d1_m01", "rho_dev_max", "d1_l1_m01", CheckKind::below, 0.042, 0.0, st,
       "worst particle anywhere: measured 3.28%, in the band (beyond it 2.54%), bound 1.28x",
       {asym}},
  };
  return p;
}
