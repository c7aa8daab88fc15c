// Scale invariance. Ideal-gas hydrodynamics has no scale of its own: a scene in units of length
// L = s, time T = s^2 and mass M = s^(d+1) (so velocities scale as 1/s, specific energies as 1/s^2,
// densities as s and pressures as 1/s) is the same dimensionless problem, and SPH must give the
// same numbers in it up to round-off. A hidden absolute epsilon (a tolerance on h, a time
// comparison, a floor on a speed or a density) breaks this, usually only at one end of the range,
// so the scenes are run at s = 1e10 and 1e-10 beside their twin in unit scale, which takes its own
// timesteps, and compared particle by particle at every step (setup/frame_twin.hpp, unboosted). With s = 1e+-10 the scaled quantities span 1e-40 to 1e40 in 3D, far inside double
// precision. Scenes: the Sod tube (walls, shocks, a contact) and the APR gas box (splits and merges,
// a fixed zone, individual timesteps in its 1D default). What is left is round-off: the scaled
// state is rounded once at the set-up (s is not a power of two) and each run sums its own order.
#include <algorithm>
#include <cmath>
#include <memory>

#include "verification/problem.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/scale_scene.hpp"
#include "verification/setup/scene.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_scene_params(p, "sod_shock", {"sod_shock", "apr_static_box"});
  p.declare("scale", 1e10, "s: the run's units are length s, time s^2, mass s^(dim+1)",
            ParamSet::in_range(1e-30, 1e30));
  p.set_default("n_snapshots", 0L);
}

Units units_of(const ParamSet& ps, int dim) {
  const double s = ps.real("scale");
  return {s, s * s, std::pow(s, dim + 1)};
}

// The host's t_end is the scene's in the scaled units, unless the user set it; in 3D the scene is
// the Sod tube at nx 32 (its own 3D default, 64, with its twin is 4x past a minute on two cores).
void scaled_end(ParamSet& ps, int dim) {
  if (dim == 3 && ps.text("scene") == "sod_shock") ps.set_default_unless_set("scene_set", std::string("nx=32"));
  const Scene scene = make_scene(ps);
  ps.set_default_unless_set("t_end", scene.params.real("t_end") * units_of(ps, dim).time);
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const Scene scene = make_scene(ps);
  const Units u = units_of(ps, D);
  auto unit = std::make_unique<Simulation<D>>();
  unit->defects = sim.defects;
  setup_scene(scene, *unit, true);
  unit->initialise();
  double c = 0.0;
  for (std::size_t i = 0; i < unit->particles.size(); ++i)
    c = std::max(c, particle_sound_speed(unit->hydro.eos, unit->particles, i, unit->particles.u[i]));
  // Added before the scene's own modules, so both runs are compared before APR acts at this time.
  sim.add_module(std::make_unique<FrameTwin<D>>(std::move(unit), Vec<D>::Zero(), c, u));
  setup_scene(scene, sim, fresh);
  scale_settings(sim, u);
  if (fresh) scale_state(sim.particles, u);
}

template <int D>
Measurement measure(const ParamSet&, const Simulation<D>& sim, int) {
  const FrameTwin<D>* twin = find_module<FrameTwin>(sim);
  twin->compare(sim);
  const FrameDiff& d = twin->peak();
  Measurement m;
  add_diff_metrics(m.metrics, "scale", d);
  // A particle without its twin (another level, or none within h/2) counts as a difference of 1.
  m.metrics["scale_diff_max"] = std::max(d.max(), d.unmatched > 0 ? 1.0 : 0.0);
  return m;
}

// A run states the scaled t_end itself, so no default moves it.
RunSpec run(const std::string& label, const std::string& scene, long dim, const std::string& set, double t_end,
            double s) {
  return {label,
          scene + "_" + std::to_string(dim) + "d",
          s,
          {"scene=" + scene, "dim=" + std::to_string(dim), "scene_set=" + set + ";t_end=" + ParamSet::value_text(t_end),
           "scale=" + ParamSet::value_text(s), "t_end=" + ParamSet::value_text(t_end * s * s), "h_tolerance=1e-13"}};
}

std::vector<RunSpec> runs(Tier t) {
  const std::string sod1 = "nx=128", sod3 = "nx=16", box1 = "nx=32", box2 = "nx=16";
  std::vector<RunSpec> v{run("sod_d1_up", "sod_shock", 1, sod1, 0.2, 1e10),
                         run("sod_d1_down", "sod_shock", 1, sod1, 0.2, 1e-10),
                         run("aprbox_d1_up", "apr_static_box", 1, box1, 1.0, 1e10),
                         run("aprbox_d1_down", "apr_static_box", 1, box1, 1.0, 1e-10),
                         run("aprbox_d2_up", "apr_static_box", 2, box2, 0.3, 1e10),
                         run("aprbox_d2_down", "apr_static_box", 2, box2, 0.3, 1e-10)};
  if (t != Tier::smoke) {
    v.push_back(run("sod_d3_up", "sod_shock", 3, sod3, 0.2, 1e10));
    v.push_back(run("sod_d3_down", "sod_shock", 3, sod3, 0.2, 1e-10));
  }
  return v;
}

}  // namespace

APRSPH_PROBLEM(scale_invariance) {
  Problem p;
  p.name = "scale_invariance";
  p.summary = "Sod and the APR gas box in units scaled by 1e10 and 1e-10 against their unit-scale twins";
  p.declare = declare;
  p.dimension_defaults = scaled_end;
  // The scene and its twin.
  p.particle_estimate = [](const ParamSet& ps, int) { return 2.0 * scene_particle_estimate(ps); };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::vector<Tier> st{Tier::standard, Tier::full};
  const std::string snap = "time_snap_absolute", ramp = "ramp_depth_coarse", htol = "h_tolerance_absolute";
  // Round-off bound: the scaled state is rounded once at the set-up (1e-16 relative), each run sums
  // in its own order, and 50-240 steps carry it: measured 4e-14 to 2.4e-12 over these runs (the
  // Galilean twin's are 1.7e-14 to 1.5e-13); 1e-10 is 40x the largest, and any absolute epsilon that
  // bites moves a run by 1e-7 or more. h_tolerance is 1e-13 in these runs: at the default 1e-6 the
  // h-rho iteration stops within 1e-6 of the root, which iterate it stops at is itself round-off,
  // and the switch's time difference of div v turns a 1e-7 change of rho into alpha differences of 1.
  const std::string roundoff = "largest difference from the unit-scale twin over every step and particle "
                               "(positions in h, velocities in c, rho and u relative, alpha; 1 for a particle "
                               "without its twin): ";
  auto check = [&](const std::string& run, const std::string& measured, std::vector<std::string> catches,
                   std::vector<Tier> tiers) {
    return Check{"scale_" + run, "scale_diff_max", run, CheckKind::below, 1e-10, 0.0, std::move(tiers),
                 roundoff + "measured " + measured + "; bound: round-off, 40x the largest measured", std::move(catches)};
  };
  // The gas box at 1e10 (aprbox_*_up, measured 5.3e-13 and 6.4e-13) is reported, not gated: no
  // injected defect bites at the large end in gas at rest (Newton reaches h exactly there, so even an
  // absolute h tolerance is met), so a bound on it could not be shown to fail.
  p.checks = {
      check("sod_d1_up", "1.1e-12 (s = 1e10; an absolute h tolerance never converges there)", {htol}, all),
      check("sod_d1_down", "2.4e-12 (s = 1e-10: t_end 2e-21, which an absolute 1e-12 snap to the stop ends after "
                           "one step)", {snap, htol}, all),
      check("aprbox_d1_down", "2.0e-12 (an h-ramp depth bisected to w/4096 only, the old code, gives 1.0 in alpha)",
            {snap, ramp, htol}, all),
      check("aprbox_d2_down", "6.1e-13", {snap, htol}, all),
      check("sod_d3_up", "1.2e-12", {htol}, st),
      check("sod_d3_down", "1.2e-12", {snap, htol}, st),
  };
  return p;
}
