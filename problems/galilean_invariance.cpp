// Galilean invariance across periodic edges. The SPH equations see only relative positions and
// velocities, so a scene of the catalogue boosted by a uniform velocity V (an APR zone moving with
// the gas) must, in the co-moving frame x - V t, v - V, reproduce the scene at rest up to
// round-off. With V at Mach 1 and 5 along a diagonal of the periodic box every particle crosses the
// box's edges, on every axis, once to several times, which the other problems never make it do
// (their particles barely move, or meet walls): so this is where a slip in wrapping positions, in
// the minimum-image separations or the tree's periodic images, or in a moving zone's centre shows.
// Scenes: the linear sound wave (3D), the periodic Sod tube (2D: shocks, a contact and rarefactions
// crossing the edges too) and the gas box with its APR zone (3D, individual timesteps; the zone
// starts across the x edge, so its periodic images are in play from the first step), each run
// next to its rest-frame twin (setup/frame_twin.hpp), which takes its own timesteps. What is left
// is round-off: positions carry V t in their last bits (eps L per step), velocities V (eps V per
// kick), and the two runs sum their neighbours in different tree orders.
#include <cmath>
#include <memory>

#include "solver/core/error.hpp"
#include "verification/problem.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/frame_twin.hpp"
#include "verification/setup/scene.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_scene_params(p, "sound_wave", {"sound_wave", "sod_shock", "apr_static_box"});
  p.declare("mach", 1.0, "frame speed over the largest sound speed at t = 0", ParamSet::at_least(0.0));
  p.declare("diagonal", std::string("+++"), "signs of the frame velocity along the box diagonal, one per axis",
            ParamSet::Constraint{std::nullopt, [](const ParamSet::Value& v) {
                                   const auto& t = std::get<std::string>(v);
                                   return !t.empty() && t.size() <= 3 && t.find_first_not_of("+-") == std::string::npos
                                              ? std::string()
                                              : std::string("must be one '+' or '-' per axis (e.g. +-+)");
                                 },
                                 "one '+' or '-' per axis"});
  p.set_default("dim", 3L);
  p.set_default("t_end", 1.0);
  p.set_default("n_snapshots", 0L);
}

// Mach times the largest sound speed of the rest-frame state, along the box diagonal with the signs
// of `diagonal`: each axis is crossed at the same rate, once per |L| / |V|.
template <int D>
Vec<D> frame_velocity(const ParamSet& ps, const Simulation<D>& rest, double* c_ref) {
  const std::string& signs = ps.text("diagonal");
  if (signs.size() < static_cast<std::size_t>(D) ||
      signs.find_first_not_of("+-") != std::string::npos)
    throw InputError("parameter 'diagonal' must hold one '+' or '-' per axis, got '" + signs + "'");
  double c = 0.0;
  for (std::size_t i = 0; i < rest.particles.size(); ++i)
    c = std::max(c, particle_sound_speed(rest.hydro.eos, rest.particles, i, rest.particles.u[i]));
  Vec<D> d;
  for (int k = 0; k < D; ++k) d[k] = (signs[k] == '-' ? -1.0 : 1.0) * rest.box.length(k);
  *c_ref = c;
  return ps.real("mach") * c * d.normalized();
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const Scene scene = make_scene(ps);
  // The rest frame: the scene itself with the run's defects, from t = 0 (also on a restart, when it
  // catches up in its own steps).
  auto rest = std::make_unique<Simulation<D>>();
  rest->defects = sim.defects;
  rest->box.defect_wrap_x_length = sim.box.defect_wrap_x_length;
  setup_scene(scene, *rest, true);
  rest->initialise();
  double c_ref = 0.0;
  const Vec<D> v = frame_velocity(ps, *rest, &c_ref);
  sim.add_module(std::make_unique<FrameTwin<D>>(std::move(rest), v, c_ref));
  setup_scene(scene, sim, fresh);
  if (fresh)
    for (auto& x : sim.particles.vel) x += v;
  // Every zone moves with the gas.
  for (const auto& m : sim.modules())
    if (auto* apr = dynamic_cast<Apr<D>*>(m.get()))
      for (auto& r : apr->config().regions) {
        if (r.kind == RegionKind::fixed) r.kind = RegionKind::moving;
        r.velocity += v;
      }
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const FrameTwin<D>* twin = find_module<FrameTwin>(sim);
  twin->compare(sim);
  const FrameDiff& d = twin->peak();
  Measurement m;
  add_diff_metrics(m.metrics, "frame", d);
  // Edge crossings per axis of a particle over the run: |V| t / |L| (the same on every axis).
  double diag = 0.0;
  for (int k = 0; k < D; ++k) diag += sim.box.length(k) * sim.box.length(k);
  m.metrics["frame_speed"] = twin->velocity().norm();
  m.metrics["edge_crossings"] = twin->velocity().norm() * sim.time / std::sqrt(diag);
  (void)ps;
  return m;
}

RunSpec run(const std::string& label, const std::string& scene, long dim, const std::string& set, double mach,
            const std::string& diagonal, double t_end) {
  return {label,
          scene + "_" + std::to_string(dim) + "d",
          mach,
          {"scene=" + scene, "dim=" + std::to_string(dim), "scene_set=" + set, "mach=" + std::to_string(mach),
           "diagonal=" + diagonal, "t_end=" + std::to_string(t_end)}};
}

// Mach 1 along (+, +, +), Mach 5 along (-, +, -), so both the upper and the lower edges are crossed.
std::vector<RunSpec> runs(Tier) {
  const std::string wave = "nx=16;n_transverse=8", sod = "nx=32;boundary=periodic", box = "nx=10;apr.centre_x=0.85";
  return {run("wave_d3_m1", "sound_wave", 3, wave, 1.0, "+++", 1.0),
          run("wave_d3_m5", "sound_wave", 3, wave, 5.0, "-+-", 1.0),
          run("sod_d2_m1", "sod_shock", 2, sod, 1.0, "++", 0.2),
          run("sod_d2_m5", "sod_shock", 2, sod, 5.0, "-+", 0.2),
          run("aprbox_d3_m1", "apr_static_box", 3, box, 1.0, "+++", 0.5),
          run("aprbox_d3_m5", "apr_static_box", 3, box, 5.0, "-+-", 0.5)};
}

}  // namespace

APRSPH_PROBLEM(galilean_invariance) {
  Problem p;
  p.name = "galilean_invariance";
  p.summary = "scenes boosted to Mach 1 and 5 along the periodic box's diagonal against their rest frame";
  p.declare = declare;
  // The scene and its rest-frame twin.
  p.particle_estimate = [](const ParamSet& ps, int) { return 2.0 * scene_particle_estimate(ps); };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string wrap = "wrap_x_length", zone = "apr_zone_raw_distance";
  // Round-off bound of the wave and the tube: a position carries one rounding of eps (L / h) per
  // step and a velocity one of eps M (the frame's Mach number) per kick; over the runs' 54 and 86
  // steps that sums to 2.6e-12 and 1.3e-12 (L / h 19 and 64); 1e-11 is ~4x that.
  const std::string roundoff = "largest difference from the rest-frame run in the co-moving frame over every step "
                               "and particle (positions in h, velocities in c, rho and u relative, alpha): ";
  p.checks = {
      {"frame_wave_m1", "frame_diff_max", "wave_d3_m1", CheckKind::below, 1e-11, 0.0, st,
       roundoff + "measured 1.7e-14 (0.8 edge crossings per axis); bound: round-off, eps (L/h + M) summed over "
       "the steps, 2.6e-12, x4; wrapping by the x length on every axis gives 0.16",
       {wrap}},
      {"frame_wave_m5", "frame_diff_max", "wave_d3_m5", CheckKind::below, 1e-11, 0.0, st,
       roundoff + "measured 8.1e-14 (4.1 crossings per axis); bound as at Mach 1; the wrong wrap gives 84",
       {wrap}},
      {"frame_sod_m1", "frame_diff_max", "sod_d2_m1", CheckKind::below, 1e-11, 0.0, st,
       roundoff + "periodic Sod in 2D, measured 7.7e-14; bound: round-off, 1.3e-12 summed over 86 steps, x8; the "
       "wrong wrap gives 0.18",
       {wrap}},
      {"frame_sod_m5", "frame_diff_max", "sod_d2_m5", CheckKind::below, 1e-11, 0.0, st,
       roundoff + "measured 1.5e-13 (1.1 crossings per axis); bound as at Mach 1; the wrong wrap gives 0.41",
       {wrap}},
      {"frame_aprbox_m1", "frame_diff_max", "aprbox_d3_m1", CheckKind::below, 1e-8, 0.0, st,
       roundoff + "the APR box with individual timesteps, its zone moving with the gas from across the x edge "
       "(centre x = 0.85), measured 1.07e-9, all of it the h-rho iteration's stopping (h_tolerance 1e-10: the two "
       "runs' round-off can stop it an iteration apart, within d h_tolerance of the root; at 1e-13 the "
       "difference is 8.5e-13); bound 9x; zone membership without the minimum image gives 0.50",
       {zone}},
      {"frame_aprbox_m5", "frame_diff_max", "aprbox_d3_m5", CheckKind::below, 1e-8, 0.0, st,
       roundoff + "measured 1.08e-9 (1.4 crossings per axis, the zone's centre wrapping too); bound as at Mach 1; "
       "membership without the minimum image gives 0.97",
       {zone}},
      {"frame_matched_aprbox_m5", "frame_unmatched", "aprbox_d3_m5", CheckKind::conservation_bound, 0.0, 0.0, st,
       "every particle of the boosted run has its rest-frame twin (same level, within h/2, the same count): "
       "the zone splits and merges the same particles in both frames; measured 0; membership without the "
       "minimum image leaves 79 unmatched",
       {zone}},
  };
  return p;
}
