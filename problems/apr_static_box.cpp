// A uniform gas at rest in a periodic box (cubic lattice) with a fixed refinement zone: 1 and 3
// levels, refine and derefine, 1D/2D/3D. Every deviation from rest is produced by APR, so the
// density blip at the zone boundary (Nealon & Price 2025, sec. 5: ~5% in small-amplitude waves;
// Phantom here: -2.5% inside, +2-3% outside, single particles 7-21% off) is measured directly,
// with the background noise far from the boundary, velocity noise and the conservation ledger.
// Split children relax by pressure forces; what they radiate is the noise. Run >= 10 sound
// crossings of the zone (diameter 0.5, c_s = 1: t = 5) in 1D; 2D/3D smoke runs are shorter.
#include "verification/metrics/noise_trend.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_gas_box.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_gas_box(p);
  declare_apr_params(p, 1, 0.25, 0.5);
  p.set_default("t_end", 5.0);
}

// label, dims, nx, levels, mode, t_end, extra overrides (the remedy).
RunSpec run(const std::string& label, long dim, long nx, long levels, const std::string& mode, double t_end,
            const std::string& variant = "apr", std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"dim=" + std::to_string(dim), "nx=" + std::to_string(nx),
                             "apr.levels=" + std::to_string(levels), "apr.mode=" + mode,
                             "t_end=" + std::to_string(t_end)};
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, variant, static_cast<double>(nx), o};
}

// The remedies compared in the full tier (1D and 2D, one level, refine): see the report table.
// Each lists every setting that differs from the defaults (apr_params.hpp), so the names keep
// their meaning when the defaults change. "off" turns off the default ramp, peak gradient, child
// relaxation, children's alpha_max and curvature shift.
const std::vector<std::pair<std::string, std::vector<std::string>>>& remedies() {
  using V = std::vector<std::string>;
  auto off = [](const V& v) {  // the remedy's own settings come last, so they win
    V all{"apr.h_ramp=0", "apr.relax_iterations=0", "peak_gradient=false", "apr.child_alpha_max=false",
          "apr.split_curvature=false"};
    all.insert(all.end(), v.begin(), v.end());
    return all;
  };
  static const std::vector<std::pair<std::string, V>> r{
      {"plain", off({"apr.split_h_factor=0.2", "apr.split_nn_factor=0.35", "apr.buffer=0"})},
      {"buffer", off({"apr.split_h_factor=0.2", "apr.split_nn_factor=0.35"})},
      {"buffer_sep050_massh", off({})},
      {"buffer_sep050", off({"number_density_h=true"})},  // the previous default
      {"plain_numberh", off({"apr.split_h_factor=0.2", "apr.split_nn_factor=0.35", "apr.buffer=0",
                             "number_density_h=true"})},
      {"buffer_sep035", off({"apr.split_h_factor=1", "apr.split_nn_factor=0.35", "number_density_h=true"})},
      {"ramp4_massh",
       {"apr.h_ramp=4", "apr.relax_iterations=0", "peak_gradient=false", "apr.child_alpha_max=false",
        "apr.split_curvature=false"}},
      {"ramp8_massh",
       {"apr.relax_iterations=0", "peak_gradient=false", "apr.child_alpha_max=false", "apr.split_curvature=false"}},
      {"ramp8_numberh",
       {"number_density_h=true", "apr.relax_iterations=0", "peak_gradient=false", "apr.child_alpha_max=false",
        "apr.split_curvature=false"}},
      {"ramp8_peak",
       {"apr.relax_iterations=0", "peak_gradient=true", "apr.child_alpha_max=false", "apr.split_curvature=false"}},
      {"ramp8_relax20_parentalpha", {"apr.child_alpha_max=false", "apr.split_curvature=false"}},
      // The previous default (peak gradient in 1D only, children at alpha_max), and the default:
      // the same with the curvature shift of the children (apr.split_curvature).
      {"ramp8_relax20", {"apr.split_curvature=false"}},
      {"ramp8_relax20_curvature", {}},
      // The previous default: relaxation of each pair's separation only, gradient limit 0.1.
      {"ramp8_relax20_separation",
       {"apr.relax_translate=false", "apr.relax_gradient_limit=0.1", "apr.split_curvature=false"}},
      {"ramp8_relax20_limit01", {"apr.relax_gradient_limit=0.1", "apr.split_curvature=false"}},
      {"ramp8_relax20_peak", {"peak_gradient=true", "apr.split_curvature=false"}},
      {"ramp8_relax20_nopeak", {"peak_gradient=false", "apr.split_curvature=false"}},
      {"ramp8_relax20_boost12", {"apr.h_boost=1.2", "apr.split_curvature=false"}},
      {"ramp8_relax20_hfact13", {"h_fact=1.3", "apr.split_curvature=false"}},
      // Wendland C4 needs no peak gradient against pairing at the ramp's h. Peak blip 1D 0.97%
      // (h_fact 1.4: 1.18%, at the coarse particle next to the boundary in the first step), 2D
      // 1.27% (1.86%), against the default's 1.16% and 0.67%; 1D energy drift 6.9e-4 (5.3e-5).
      {"ramp8_relax20_wendland4_hfact15",
       {"kernel=wendland4", "h_fact=1.5", "peak_gradient=false", "apr.split_curvature=false"}},
      {"buffer_sep050_relax5", off({"number_density_h=true", "apr.relax_iterations=5", "apr.relax_factor=0.1", "apr.relax_gradient_limit=1e30"})},
      {"buffer_sep050_relax20", off({"number_density_h=true", "apr.relax_iterations=20", "apr.relax_factor=0.1",
                                           "apr.relax_gradient_limit=1e30"})},
      {"buffer_sep050_wendland2", off({"number_density_h=true", "kernel=wendland2", "h_fact=1.3"})},
      {"buffer_sep050_hfact15", off({"number_density_h=true", "h_fact=1.5"})},
  };
  return r;
}

std::vector<RunSpec> runs(Tier t) {
  // Runs with round-off conservation checks (com_*) take global steps; the rest the default
  // individual steps, and d1_l1_refine_its repeats d1_l1_refine with them.
  const std::vector<std::string> global{"individual_timesteps=false"};
  std::vector<RunSpec> v{run("d1_l1_refine", 1, 64, 1, "refine", 5.0, "apr", global),
                         run("d1_l1_refine_its", 1, 64, 1, "refine", 5.0, "apr_individual"),
                         run("d1_l3_refine", 1, 32, 3, "refine", 5.0),
                         run("d1_l1_derefine", 1, 128, 1, "derefine", 5.0),
                         run("d2_l1_refine", 2, 24, 1, "refine", 1.0),
                         run("d3_l1_refine", 3, 10, 1, "refine", 0.3, "apr", global)};
  // Long-run stability: 10^5 global steps (t ~ 226 in 1D, hundreds of sound crossings of the zone;
  // 3D 10^3 in the full tier), the noise's trend over the run's quarters.
  const std::vector<std::string> long_run{"individual_timesteps=false", "max_steps=100000"};
  v.push_back(run("d1_l1_long", 1, 64, 1, "refine", 1e5, "apr_long", long_run));
  if (t == Tier::smoke) return v;
  v.push_back(run("d2_l1_derefine", 2, 32, 1, "derefine", 5.0));
  v.push_back(run("d2_l3_refine", 2, 24, 3, "refine", 2.0));
  v.push_back(run("d3_l1_refine_n16", 3, 16, 1, "refine", 1.0));
  if (t == Tier::standard) return v;
  for (const auto& [name, o] : remedies()) {
    v.push_back(run("remedy_" + name + "_d1", 1, 64, 1, "refine", 5.0, "remedy_" + name + "_1d", o));
    // The plain 0.2 h separation makes tight 1D pairs whose expansion drives u negative (t ~ 0.23).
    v.back().expect_failure = name == "plain" || name == "buffer" || name == "plain_numberh";
    v.push_back(run("remedy_" + name + "_d2", 2, 32, 1, "refine", 5.0, "remedy_" + name + "_2d", o));
  }
  v.push_back(run("d3_l1_refine_n24", 3, 24, 1, "refine", 5.0));
  v.push_back(run("d3_l1_long", 3, 10, 1, "refine", 1e5, "apr_long", long_run));  // 19 min on one core
  return v;
}

// The gas box with the noise trend over the run's quarters (metrics/noise_trend.hpp).
template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  setup_gas_box<D>(ps, sim, fresh, [&ps](Simulation<D>& s) {
    const Box<D> box = s.box;
    s.add_module(std::make_unique<NoiseTrend<D>>([ps, box](double t) { return apr_centre_at<D>(ps, box, t); },
                                                 apr_radii(ps), ps.real("rho0"), ps.real("cs0"), ps.real("t_end"),
                                                 ps.integer("max_steps")));
  });
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim) {
  Measurement m = measure_gas_box(ps, sim);
  if (const NoiseTrend<D>* trend = find_module<NoiseTrend>(sim)) trend->add_metrics(m.metrics);
  return m;
}

}  // namespace

APRSPH_PROBLEM(apr_static_box) {
  Problem p;
  p.name = "apr_static_box";
  p.summary = "uniform gas at rest with a fixed APR zone: boundary blip, background and velocity noise, ledger";
  p.declare = declare;
  // 3D: a 16^3 lattice (the standard tier's d3_l1_refine_n16); the 64^3 of 1D/2D would take
  // ~9000 s on two cores (`--set nx=64`).
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("nx", 16L);
  };
  bind_gas_box(p);
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int) { return measure(ps, sim); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string asym = "apr_asymmetric_split";
  // Blip thresholds are regression gates at ~1.3x the measured value with the default remedies
  // (h ramp with mass-based h, peak gradient in 1D, child relaxation with translation, 0.5 r_nn
  // children, merge buffer), or the 1% where that is met with room (3D). The 1% is met in
  // 2D and 3D, not in 1D (1.16%): there the peak comes after the first step, from the ringing of
  // the split's noise and the h ramp's own equilibrium offset (-0.7% in the ramp once damped).
  p.checks = {
      {"com_d1", "com_drift", "d1_l1_refine", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "children symmetric about the parent keep the centre of mass (gas at rest): measured 2.5e-14 lattice "
       "spacings (round-off); an asymmetric split moves it 0.125",
       {asym}},
      {"com_d3", "com_drift", "d3_l1_refine", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "3D centre of mass: measured 2.8e-14 spacings; an asymmetric split moves it 2.4e-3", {asym}},
      {"blip_max_d1", "blip_max", "d1_l1_refine", CheckKind::below, 0.015, 0.0, st,
       "peak |drho/rho| within 2h of the boundary, 1D, one level, 10 zone crossings: measured 1.16% with the "
       "defaults (h ramp, peak gradient, child relaxation with translation); 1.76% with separation-only "
       "relaxation, where the first step's quadrature dipole ~(dx/h)^2/32 |h^2 W'| set it; 6.56% with "
       "number-density h, 9.05% with mass-based h alone (Phantom: -2.5%/+3%, single particles 7-21%); issue "
       "target 1% not met in 1D; bound 1.3x; an asymmetric split gives 16.2%",
       {asym}},
      {"blip_max_d2", "blip_max", "d2_l1_refine", CheckKind::below, 0.0075, 0.0, st,
       "2D disc zone: measured 0.59% with the defaults (0.57% without the curvature shift, 0.93% with "
       "separation-only relaxation, 5.01% with number-density h, 14.0% with mass-based h alone; without the "
       "merge buffer 2118%: hovering children merged back); the issue's 1% is met here; bound 1.27x; an "
       "asymmetric split gives 3.88%",
       {asym}},
      {"blip_max_d3", "blip_max", "d3_l1_refine", CheckKind::below, 0.010, 0.0, st,
       "3D sphere zone, 10^3, t = 0.3: measured 0.82% with the defaults (2.66% with separation-only "
       "relaxation, 4.18% without relaxation); bound: the issue's 1% (16^3 to t = 1: 0.49%, 24^3 to t = 5: "
       "0.47%, standard and full tiers); an asymmetric split gives 11.2%",
       {asym}},
      {"blip_max_its_d1", "blip_max", "d1_l1_refine_its", CheckKind::below, 0.015, 0.0, st,
       "the 1D box with individual timesteps (the problem's default): measured 1.16% as with global steps; "
       "the same bound as blip_max_d1; an asymmetric split gives 16.0%",
       {asym}},
      {"momentum_its_d1", "momentum_drift_max", "d1_l1_refine_its", CheckKind::conservation_bound, 1e-11, 0.0, st,
       "individual timesteps do not conserve momentum to round-off (pair forces are kicked over different step "
       "lengths): largest over the run measured 1.28e-12 (7.1e-14 at the end), bound 7.8x, stated rather than round-off; an asymmetric split gives "
       "4.4e-4",
       {asym}},
      {"blip_rms_d1", "blip_rms", "d1_l1_refine", CheckKind::below, 0.0105, 0.0, st,
       "rms |drho/rho| in the band: measured 0.81% (1.15% with separation-only relaxation, 4.0% with "
       "number-density h, 5.6% with mass-based h alone: the paper's ~5% blip); bound 1.3x; asymmetric split "
       "8.96%",
       {asym}},
      {"background_rms_d1", "background_rms", "d1_l1_refine", CheckKind::below, 0.0075, 0.0, st,
       "rms |drho/rho| away from the boundary (noise radiated by the split): measured 0.61% (0.58% with "
       "separation-only relaxation, 0.65% with number-density h, 0.88% mass-based h alone; Phantom ~1%); "
       "bound 1.22x; asymmetric split 1.68%",
       {asym}},
      {"v_noise_d3", "v_noise", "d3_l1_refine", CheckKind::below, 0.0023, 0.0, st,
       "peak rms speed / c_s in gas that should be at rest, 3D: measured 0.170% (0.36% with separation-only "
       "relaxation, 1.53% with number-density h, 2.27% with mass-based h alone); bound 1.36x; asymmetric split "
       "3.15%. Not comparable with Phantom's 1.2e-2 in its Sod tube: this is the quintic on a cubic lattice, "
       "rms over the whole box; Phantom's tube at rest with Wendland C2 (sod_shock d3_rest_apr_n64) gives "
       "v_rms 1.64e-2 over the tube, 2.39e-2 in the zone",
       {asym}},
      // The whole box (issue 19's targets: every particle at every step within 1% of rho0, every
      // shell one lattice h wide about the zone centre within 0.3% on average, rms speed 1e-3 c_s):
      // regression bounds at ~1.3x the measured value where a target is not met.
      {"rho_dev_max_d1", "rho_dev_max", "d1_l1_refine", CheckKind::below, 0.0167, 0.0, st,
       "worst particle anywhere at any step, 1D: measured 1.28%, in the h ramp 0.05 inside the boundary (the "
       "band's own peak 1.16%); target 1% not met; bound 1.3x; an asymmetric split gives 16.2%",
       {asym}},
      {"shell_mean_max_d1", "shell_mean_max", "d1_l1_refine", CheckKind::below, 0.0165, 0.0, st,
       "largest mean drho/rho0 of a shell one lattice h wide, 1D: measured 1.27% at r = 0.20 (the ramp's "
       "equilibrium offset inside the zone); target 0.3% not met; bound 1.3x; an asymmetric split gives 8.0%",
       {asym}},
      {"v_noise_d1", "v_noise", "d1_l1_refine", CheckKind::below, 0.0062, 0.0, st,
       "peak rms speed / c_s over the box, 1D: measured 0.477%; target 0.1% not met; bound 1.3x; an asymmetric "
       "split gives 2.8%",
       {asym}},
      {"rho_dev_max_d1_l3", "rho_dev_max", "d1_l3_refine", CheckKind::below, 0.048, 0.0, st,
       "three nested levels, 1D, with the h ramp through every shell (ending where the next shell begins): "
       "worst particle 3.70% at the boundaries; target 1% not met; "
       "bound 1.29x; the shells unramped give 8.75%, an asymmetric split 15.3%",
       {asym, "apr_nested_ramp_off"}},
      {"rho_dev_max_d1_derefine", "rho_dev_max", "d1_l1_derefine", CheckKind::below, 0.0215, 0.0, st,
       "derefined zone, 1D: worst particle 1.65% at the boundary; target 1% not met; bound 1.3x; the density "
       "sum without the particle's own W(0) gives 36%",
       {"density_no_self"}},
      {"rho_dev_max_d2", "rho_dev_max", "d2_l1_refine", CheckKind::below, 0.028, 0.0, st,
       "worst particle anywhere at any step, 2D: measured 2.15% at the zone centre at t = 0.19, where the "
       "boundary's inward noise focuses (band peak 0.59%; 2.88% two steps in without the children's curvature "
       "shift, whose pairs leave a hole there); target 1% not met; bound 1.3x; an asymmetric split gives 4.91%",
       {asym}},
      {"v_noise_d2", "v_noise", "d2_l1_refine", CheckKind::below, 0.0037, 0.0, st,
       "peak rms speed / c_s over the box, 2D: measured 0.287% (0.453% without the curvature shift); target 0.1% "
       "not met; bound 1.3x; an asymmetric split gives 1.35%",
       {asym}},
      {"rho_dev_max_d3", "rho_dev_max", "d3_l1_refine", CheckKind::below, 0.010, 0.0, st,
       "worst particle anywhere at any step, 3D 10^3 to t = 0.3: measured 0.82%, in the band; bound: the "
       "issue's 1% (16^3 to t = 1 does not meet it: rho_dev_max_d3_n16); an asymmetric split gives 11.2%",
       {asym}},
      {"shell_mean_max_d3", "shell_mean_max", "d3_l1_refine", CheckKind::below, 0.010, 0.0, st,
       "largest shell mean, 3D 10^3: measured 0.77% at the zone centre; target 0.3% not met; bound 1.3x; an "
       "asymmetric split gives 2.27%",
       {asym}},
      {"rho_dev_max_d3_n16", "rho_dev_max", "d3_l1_refine_n16", CheckKind::below, 0.0245, 0.0, {Tier::standard, Tier::full},
       "3D 16^3 to t = 1: worst particle 1.90% at the zone centre at t = 0.18, the boundary's inward noise "
       "focusing (band peak 0.49%); target 1% not met; bound 1.29x; an asymmetric split gives 19.0%",
       {asym}},
      {"rho_dev_max_d2_l3", "rho_dev_max", "d2_l3_refine", CheckKind::below, 0.26, 0.0, {Tier::standard, Tier::full},
       "three nested levels, 2D: worst particle 19.35% at the centre at t = 0.065 (shell mean there 10.8%), the "
       "split cascade's inward noise focusing, with or without the h ramp through the shells; target 1% not met "
       "by a factor 20; bound 1.34x; an asymmetric split gives 41.8%, the shells unramped (mass h) 62.1%",
       {asym, "apr_nested_ramp_off"}},
      {"blip_max_d2_l3", "blip_max", "d2_l3_refine", CheckKind::below, 0.06, 0.0, {Tier::standard, Tier::full},
       "three nested levels, 2D, peak |drho/rho| within 2h of any boundary over the run: measured 4.63% with the "
       "h ramp through every shell; target 1% not met; bound 1.3x; the "
       "shells unramped (mass h) give 62.1%, an asymmetric split 20.4%",
       {"apr_nested_ramp_off", asym}},
      {"rho_dev_max_d2_derefine", "rho_dev_max", "d2_l1_derefine", CheckKind::below, 0.16, 0.0, {Tier::standard, Tier::full},
       "derefined zone, 2D: worst particle 12.3% at the boundary in the first steps (shell mean 3.8%, rms speed "
       "3.2% of c_s); target 1% not met; bound 1.3x; the density sum without its own W(0) gives 26.8%",
       {"density_no_self"}},
      {"energy_d1", "energy_drift_max", "d1_l1_refine", CheckKind::conservation_bound, 3.5e-5, 0.0, st,
       "splits conserve kinetic + thermal exactly (ledger 0); what is left is leapfrog error of the relaxing "
       "children: largest over the run measured 2.64e-5, as at the end (bound 1.33x; 4.4e-5 with separation-only relaxation, 3.2e-5 with "
       "number-density h, 7.0e-5 with mass-based h alone); asymmetric split 8.0e-5",
       {asym}},
      {"momentum_d1_long", "momentum_drift_max", "d1_l1_long", CheckKind::conservation_bound, 1e-12, 0.0, st,
       "10^5 global steps: momentum stays at round-off, largest over the run 3.8e-16 of M c_s; an asymmetric pair "
       "force gives 1.2e-7",
       {"break_symmetry"}},
      {"com_d1_long", "com_drift", "d1_l1_long", CheckKind::conservation_bound, 1e-10, 0.0, st,
       "the centre of mass over 10^5 steps: 2.3e-12 spacings; an asymmetric split moves it 0.125", {asym}},
      {"energy_d1_long", "energy_drift_max", "d1_l1_long", CheckKind::near_baseline, 0.1, 5.437e-3, st,
       "total energy over 10^5 steps (t = 226) grows linearly after the first ~1000, 2.4e-5 per unit time, to "
       "5.44e-3: the h ramp's, whose h is not the one the density sum constrains (ramp off: 6.2e-4); within 10%, "
       "both ways; doubled conductivity gives 3.2e-3, half the viscosity 6.4e-3, alpha_max everywhere 4.4e-7",
       {"conductivity_double", "viscosity_half", "no_viscosity_switch"}},
      {"v_noise_growth_d1_long", "v_noise_growth", "d1_l1_long", CheckKind::below, 1.05, 0.0, st,
       "mean rms speed of the last quarter of 10^5 steps over the second quarter's: measured 0.994 (0.42% of c_s "
       "throughout; the band's rms blip 1.039, reported): the noise neither grows nor decays; an asymmetric pair "
       "force gives 1.097",
       {"break_symmetry"}},
      invariant_check("mass", "d1_l1_refine", st,
                      "every particle's mass times 2^level is the lattice's mass m0, exactly (halving and the sum "
                      "of two siblings are exact in binary), every particle every 10 steps: 0 violations; children "
                      "taking m (1/2 +- 2^-20) break it at the first check",
                      {"apr_child_mass"}),
      invariant_check("ids", "d1_l1_refine", st,
                      "IDs unique over all particles, every 10 steps: 0 duplicates; two children given one ID "
                      "break it at the first check",
                      {"apr_duplicate_id"}),
  };
  return p;
}
