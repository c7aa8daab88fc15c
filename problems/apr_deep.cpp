// Ten nested refinement levels (a mass ratio of 2^10 = 1024 across the zone) in the gas box of
// apr_static_box (setup/apr_gas_box.hpp), in 1D and 2D: with the gas at rest about a fixed zone,
// and with the zone crossing the gas at Mach 2 (the gas streaming through it at Mach 2 in the
// zone's frame), where every particle in its path is split ten times and merged ten times. The
// finest level's spacing is 2^-10 of the coarse one in 1D, 2^-5 in 2D, and so is its Courant time:
// with individual steps the coarse gas takes one step while the core takes 1024 (1D) or 32 (2D).
// Measured: stability (the run loop's checks), the blip at each of the ten boundaries and the
// background, conservation of mass, momentum and energy (with the ledger), and the smallest step
// of the run against the finest level's Courant time, which shows whether the timestep collapses
// below what the finest particles need. The shells are one width (apr.shell_width) wide, 2.6 level-1
// spacings in 1D and 0.9 in 2D by default (3 coarse spacings in the standard tier's wide run):
// narrower than the h ramp, so this problem runs its nested shells without it, on number-density
// h (the ramp ending at each next shell gave the 1D Mach-2 run a blip of 38% against 11%).
#include <algorithm>
#include <cmath>
#include <limits>

#include "verification/problem.hpp"
#include "verification/setup/apr_gas_box.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_gas_box(p);
  declare_apr_params(p, 10, 0.01, 0.5);
  p.set_default("apr.shell_width", 0.02);
  p.set_default("nx", 64L);
  p.set_default("t_end", 0.05);
  p.set_default("max_particle_growth", 200.0);  // 1D: 64 -> ~4000 particles at ten levels
  p.set_default("apr.h_ramp", 0.0);
  p.set_default("number_density_h", true);
}

// 2D: a 16^2 lattice (finest spacing 1/512) in a zone of radius 0.04 and shells 0.04 wide (outermost
// boundary 0.4), about 8000 particles.
void dimension_defaults(ParamSet& ps, int dim) {
  if (dim == 2) {
    ps.set_default_unless_set("nx", 16L);
    ps.set_default_unless_set("apr.radius", 0.04);
    ps.set_default_unless_set("apr.shell_width", 0.04);
  }
}

// The smallest step the timestep criteria asked of any particle in the run (Simulation::dt_next
// before each step: the shortest over the particles' criteria), not the steps taken, which the run
// loop shortens to land on t_end and which bins round down to a power of two.
template <int D>
class StepProbe : public StepModule<D> {
 public:
  const char* name() const override { return "step_probe"; }
  bool observer() const override { return true; }
  void before_step(Simulation<D>& sim) override { dt_min = std::min(dt_min, sim.dt_next); }
  void save_state(std::map<std::string, double>& out) const override { out["step_probe.dt_min"] = dt_min; }
  void load_state(const std::map<std::string, double>& in) override {
    if (const auto it = in.find("step_probe.dt_min"); it != in.end()) dt_min = it->second;
  }
  double dt_min = std::numeric_limits<double>::infinity();
};

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  sim.add_module(std::make_unique<StepProbe<D>>());
  setup_gas_box(ps, sim, fresh);
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim) {
  Measurement m = measure_gas_box(ps, sim);
  auto& r = m.metrics;
  const auto& p = sim.particles;
  const double rho0 = ps.real("rho0"), c = ps.real("cs0");
  // The blip at each boundary at t_end: |rho/rho0 - 1| of the particles within 2 h of it (nearest
  // to it of all boundaries); boundary k = 1 is the outermost (levels 0 | 1).
  const std::vector<double> radii = apr_radii(ps);
  const Vec<D> centre = apr_centre_at<D>(ps, sim.box, sim.time);
  std::vector<double> worst(radii.size(), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s = sim.box.separation(p.pos[i], centre).norm();
    std::size_t k = 0;
    for (std::size_t j = 1; j < radii.size(); ++j)
      if (std::abs(s - radii[j]) < std::abs(s - radii[k])) k = j;
    if (!radii.empty() && std::abs(s - radii[k]) <= 2.0 * p.h[i])
      worst[k] = std::max(worst[k], std::abs(p.rho[i] / rho0 - 1.0));
  }
  for (std::size_t k = 0; k < worst.size(); ++k) r["blip_end_boundary" + std::to_string(k + 1)] = worst[k];
  // The finest level's Courant time, C h / c_s at its lattice h (h_fact times its spacing): the step
  // the core needs; a ratio far below 1 is a timestep collapse, far above a criterion that misses it.
  const double dx_finest = std::pow(2.0, -static_cast<double>(ps.integer("apr.levels")) / D) / ps.integer("nx");
  const double dt_courant = ps.real("c_courant") * ps.real("h_fact") * dx_finest / c;
  if (const StepProbe<D>* probe = find_module<StepProbe>(sim)) {
    r["dt_min"] = probe->dt_min;
    r["dt_min_over_courant"] = probe->dt_min / dt_courant;
  }
  r["dt_courant_finest"] = dt_courant;
  double finest = 0;
  if (p.apr_enabled())
    for (std::size_t i = 0; i < p.size(); ++i) finest += p.level[i] == ps.integer("apr.levels");
  r["n_finest"] = finest;
  return m;
}

RunSpec run(const std::string& label, const std::string& variant, long dim, double mach, double t_end,
            std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"dim=" + std::to_string(dim), "apr.velocity_x=" + std::to_string(mach),
                             "t_end=" + std::to_string(t_end)};
  if (mach != 0.0) o.push_back("apr.centre_x=0.4");
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, variant, mach, o};
}

// 1D over four coarse steps (t = 0.02: 4400 steps of the finest level), individual steps and, for
// the round-off gates, global ones. 2D with the default thin shells (0.04, 0.64 coarse spacings:
// a shell narrower than the coarse kernel) fails the 1D bounds and is kept to show it; so does the
// standard tier's 2D zone with shells three coarse spacings wide (nx 72, 145 000 particles).
std::vector<RunSpec> runs(Tier t) {
  const std::vector<std::string> thin{"nx=16", "apr.radius=0.04", "apr.shell_width=0.04"};
  RunSpec thin_rest = run("d2_rest", "apr_2d", 2, 0.0, 0.1, thin), thin_mach2 = run("d2_mach2", "apr_2d", 2, 2.0, 0.1, thin);
  thin_rest.expect_failure = thin_mach2.expect_failure = true;
  std::vector<RunSpec> v{run("d1_rest", "apr_1d", 1, 0.0, 0.02), run("d1_mach2", "apr_1d", 1, 2.0, 0.02),
                         run("d1_mach2_global", "apr_1d_global", 1, 2.0, 0.02, {"individual_timesteps=false"}),
                         thin_rest, thin_mach2};
  if (t != Tier::smoke) {
    v.push_back(run("d1_rest_global", "apr_1d_global", 1, 0.0, 0.02, {"individual_timesteps=false"}));
    RunSpec wide = run("d2_rest_wide", "apr_2d_wide", 2, 0.0, 0.02,
                       {"nx=72", "apr.radius=0.03", "apr.shell_width=0.0417", "max_particle_growth=400"});
    wide.expect_failure = true;
    v.push_back(wide);
  }
  if (t == Tier::full) {
    v.push_back(run("d1_rest_long", "apr_1d", 1, 0.0, 0.2));
    v.push_back(run("d1_mach2_long", "apr_1d", 1, 2.0, 0.15));
  }
  return v;
}

}  // namespace

APRSPH_PROBLEM(apr_deep) {
  Problem p;
  p.name = "apr_deep";
  p.summary = "Ten nested APR levels (mass ratio 1024), gas at rest and the zone at Mach 2, 1D and 2D";
  p.dims = {1, 2};
  p.declare = declare;
  p.dimension_defaults = dimension_defaults;
  bind_gas_box(p);
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int) { return measure(ps, sim); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
  p.runs = runs;
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::string asym = "apr_asymmetric_split", noheat = "apr_merge_no_energy_fix", sym = "break_symmetry";
  // Regression gates at about 1.3x the measured values (deterministic runs: the same bits with any
  // thread count); conservation gates at round-off. The kept 2D runs carry the 1D runs' gates.
  const char* blip_rest = "largest |rho/rho0 - 1| within 2 h of any of the ten boundaries, before every step: "
                          "measured 0.0938 (at t_end per boundary 0.048 to 0.089, the worst at boundary 2), bound 1.33x; an "
                          "asymmetric split gives 0.222";
  const char* blip_mach2 = "the zone at Mach 2, every particle in its path split and merged ten times: measured "
                           "0.1113, bound 1.22x; an "
                           "asymmetric split gives 0.302";
  p.checks = {
      {"blip_max_d1_rest", "blip_max", "d1_rest", CheckKind::below, 0.125, 0.0, all, blip_rest, {asym}},
      {"rho_dev_max_d1_rest", "rho_dev_max", "d1_rest", CheckKind::below, 0.125, 0.0, all,
       "the worst particle anywhere, band or not, at every sample: measured 0.0938, in the band (beyond it "
       "0.033), bound 1.33x; an asymmetric split raises the band to 0.222",
       {asym}},
      {"blip_max_d2_rest", "blip_max", "d2_rest", CheckKind::below, 0.125, 0.0, all,
       "kept to fail: 2D, ten levels at rest, fails the 1D bound with 0.687 (v_noise 21% of c_s); shells 3 coarse "
       "spacings wide (d2_rest_wide, standard tier) still give 0.49",
       {}},
      {"blip_max_d1_mach2", "blip_max", "d1_mach2", CheckKind::below, 0.136, 0.0, all, blip_mach2, {asym}},
      {"rho_dev_max_d1_mach2", "rho_dev_max", "d1_mach2", CheckKind::below, 0.136, 0.0, all,
       "the worst particle anywhere at Mach 2: measured 0.1114, beyond the band (the band 0.1113), bound 1.22x; "
       "an asymmetric split raises the band to 0.302",
       {asym}},
      {"blip_max_d2_mach2", "blip_max", "d2_mach2", CheckKind::below, 0.136, 0.0, all,
       "kept to fail: 2D at Mach 2: 8.9, a particle at ten times the density", {}},
      {"blip_max_d2_rest_wide", "blip_max", "d2_rest_wide", CheckKind::below, 0.125, 0.0, {Tier::standard, Tier::full},
       "kept to fail: 2D with shells three coarse spacings wide: 0.49, worst at the inner boundaries (0.28 to 0.35 "
       "at boundaries 8 to 10)",
       {}},
      {"v_noise_d1_mach2", "v_noise", "d1_mach2", CheckKind::below, 0.013, 0.0, all,
       "peak rms speed / c_s: measured 0.90% (at rest 0.15%), bound 1.44x; an asymmetric split gives 1.76%", {asym}},
      {"dt_d1_mach2_global", "dt_min_over_courant", "d1_mach2_global", CheckKind::above, 0.4, 0.0, all,
       "the smallest step any criterion asked for against C h / c_s of the finest lattice, Mach 2 with global "
       "steps: measured 0.56 (at rest 0.95; the splits' velocity noise raises the signal speed); a collapse at the "
       "finest level falls below the bound, 0.71x the measured; an asymmetric split gives 0.30",
       {asym}},
      {"energy_d1_mach2", "energy_drift_max", "d1_mach2", CheckKind::below, 8.6e-6, 0.0, all,
       "total energy with individual steps, largest over the run: measured 6.63e-6 (global steps 5.2e-5; 2.22e-4 "
       "while splits and merges did not wait for their neighbours nor refresh the forces about new particles), "
       "bound 1.3x; unsynchronised events give 2.22e-4, an asymmetric split 9.5e-6",
       {"apr_unsynchronised", asym}},
      {"momentum_d1_mach2", "momentum_drift_max", "d1_mach2", CheckKind::below, 1.8e-4, 0.0, all,
       "momentum with individual steps: measured 1.39e-4 of sum m (|v| + c_s), where global steps keep round-off: "
       "the multi-rate kicks of children relaxing on shorter steps than their neighbours (README, Conservation "
       "with individual timesteps); bound 1.3x; unsynchronised events give 4.98e-4",
       {"apr_unsynchronised"}},
      {"momentum_d1_mach2_global", "momentum_drift_max", "d1_mach2_global", CheckKind::conservation_bound, 1e-12, 0.0,
       all, "momentum with global steps through 10 levels of splits and merges: measured 2.2e-16", {sym}},
      {"com_d1_mach2_global", "com_drift", "d1_mach2_global", CheckKind::conservation_bound, 1e-10, 0.0, all,
       "zero momentum and symmetric children keep the centre of mass: measured 2.8e-14 coarse spacings", {asym}},
      {"energy_d1_mach2_global", "energy_drift_max", "d1_mach2_global", CheckKind::below, 7e-5, 0.0, all,
       "total energy with global steps: measured 5.17e-5, bound 1.35x; an asymmetric split gives 1.43e-4",
       {asym}},
      {"ledger_energy_d1_mach2", "ledger_energy", "d1_mach2", CheckKind::conservation_bound, 1e-13, 0.0, all,
       "the merges change kinetic + thermal only by round-off: measured 4.4e-16", {noheat}},
      invariant_check("mass", "d1_mach2", all,
                      "every particle's mass times 2^level is the lattice mass through ten levels of splits and "
                      "merges: 0 violations",
                      {"apr_child_mass"}),
      invariant_check("ids", "d1_mach2", all, "IDs unique through the splits: 0 duplicates", {"apr_duplicate_id"}),
  };
  return p;
}
