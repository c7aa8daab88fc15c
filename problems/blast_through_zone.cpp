// A Sedov-Taylor blast (sedov_blast's scene, setup/sedov_scene.hpp) whose shock crosses a fixed APR
// zone, in 2D and 3D. crossing = out: the blast goes off inside the zone, off its centre, so the
// shock leaves it at radii 0.15 to 0.25 at different times in different directions; crossing = in:
// the zone lies beside the blast, so the shock enters it at 0.13 and sweeps through it. Behind the
// shock the gas streams outward at up to 3/4 of the shock speed, so particles cross the boundary
// in numbers only while the shock passes: merged (out) or split (in) in the strongest gradients
// APR meets in the catalogue.
//
// Measured against the similarity solution (Kamm & Timmes 2007): the shock radius, from the peak
// of the shell-mean density, over particles inside and outside the zone separately, the largest
// error at any sample time once r_s >= 0.12; the L1 density error within 1.25 r_s at t_end. The
// blip: away from the shock front (|r - r_s| > max(0.2 r_s, 2 h)), where the flow is smooth, each
// particle's density against the mean of its radius' shell over the particles farther than 2 h from
// the boundary; the largest and rms deviation in the band within 2 h of the boundary, and the
// largest anywhere else away from the front (the lattice's own anisotropy, and what APR leaves
// beyond the band), at 200 times. Energy: the run's drift (individual steps: not round-off, as
// sedov_blast) and the ledger of splits and merges.
#include <algorithm>
#include <cmath>
#include <limits>

#include "reference/analytic/sedov.hpp"
#include "verification/metrics/apr_blip.hpp"
#include "verification/metrics/apr_ledger.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/sedov_scene.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

constexpr double kShockSampleRadius = 0.12;  // shock radii are sampled from r_s = 0.12 (>= 3.8 dx at nx 32)

void declare(ParamSet& p) {
  declare_sedov_params(p, 128);
  p.declare("crossing", std::string("out"),
            "out: the blast inside the zone (off its centre), the shock leaves it; in: the zone beside the blast, "
            "the shock enters it",
            ParamSet::one_of({"out", "in"}));
  declare_apr_params(p, 1, 0.2, 0.05);
  p.set_default("dim", 2L);
  p.set_default("t_end", 0.087);  // 2D: r_s = 0.34
  p.set_default("h_tolerance", 1e-10);
}

// The zone's place per crossing and the dimension's size and length (r_s(t_end) = 0.33 to 0.34).
void case_defaults(ParamSet& ps, int dim) {
  const bool in = ps.text("crossing") == "in";
  ps.set_default_unless_set("apr.centre_x", in ? 0.28 : 0.05);
  ps.set_default_unless_set("apr.radius", in ? 0.15 : 0.2);
  if (dim == 3) {
    ps.set_default_unless_set("nx", 32L);
    ps.set_default_unless_set("t_end", 0.045);
  }
}

// Peaks of the blip against the shell mean and of the shock radius error inside and outside the
// zone, sampled at the first substep after each t_end / 200 (the cold ambient gas makes the whole
// run one block of individual steps; the particles off their step are at their predicted state).
template <int D>
class BlastProbe : public StepModule<D> {
 public:
  BlastProbe(reference::SedovSolution exact, Vec<D> centre, double radius, double dx, double rho0, double every)
      : exact_(exact), centre_(centre), radius_(radius), dx_(dx), rho0_(rho0), every_(every) {}
  const char* name() const override { return "blast_probe"; }
  bool observer() const override { return true; }
  void before_step(Simulation<D>& sim) override {
    if (sim.time < next_) return;
    next_ = sim.time + every_;
    sample(sim);
  }
  void sample(const Simulation<D>& sim) {
    const auto& p = sim.particles;
    const std::size_t n = p.size();
    const double t = sim.time, r_s = exact_.shock_radius(t);
    std::vector<double> r(n), dist(n), band(n);
    std::vector<char> front(n, 0), zone(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      r[i] = p.pos[i].norm();
      const double s = sim.box.separation(p.pos[i], centre_).norm();
      zone[i] = s < radius_;
      dist[i] = std::abs(s - radius_);
      band[i] = 2.0 * p.h[i];
      front[i] = std::abs(r[i] - r_s) <= std::max(0.2 * r_s, 2.0 * p.h[i]);
    }
    // Away from the front: at it the shell means of a shock two or three h wide differ from the
    // particles' own densities by up to rho0 everywhere (the lattice's anisotropic shock), which
    // would hide any blip.
    accumulate(peak, blip_against_shells(p, r, dist, band, front));
    ++samples;
    if (r_s < kShockSampleRadius) return;
    for (int side = 0; side < 2; ++side) {
      // A side's shock counts where its peak shell is compressed by 1.25 (rho_2 = 4 rho0 for
      // gamma 5/3, smoothed to ~2.2 at 64^2) and the side holds particles 3 dx beyond the peak in both
      // directions: a true maximum, not the side's edge (the zone's far side as the shock leaves).
      const double reach = 3.0 * dx_;
      double r_lo = std::numeric_limits<double>::infinity(), r_hi = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        if (zone[i] == (side == 0)) r_lo = std::min(r_lo, r[i]), r_hi = std::max(r_hi, r[i]);
      const ShellProfile shells(p, 0.5 * dx_, 0.5, [&](std::size_t i) { return zone[i] == (side == 0); });
      const std::size_t k = shells.peak(4.0);
      const double r_peak = shells.radius(k);
      if (shells.count[k] < 4.0 || shells.mean(k) < 1.25 * rho0_ || r_peak - r_lo < reach || r_hi - r_peak < reach)
        continue;
      double& worst = side == 0 ? shock_error_in : shock_error_out;
      worst = std::max(worst, std::abs(r_peak / r_s - 1.0));
      ++(side == 0 ? shock_samples_in : shock_samples_out);
    }
  }
  // Each particle's density against the mean of its shell over the particles outside the band
  // (and not skipped), per rho0.
  BlipStats blip_against_shells(const ParticleSet<D>& p, const std::vector<double>& r, const std::vector<double>& dist,
                                const std::vector<double>& band, std::vector<char> skip) const {
    const ShellProfile away(p, 0.5 * dx_, 0.5, [&](std::size_t i) { return !skip[i] && dist[i] > band[i]; });
    std::vector<double> delta(p.size(), 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (skip[i]) continue;
      const double ref = away.at(r[i]);
      if (std::isnan(ref)) skip[i] = 1;
      else delta[i] = (p.rho[i] - ref) / rho0_;
    }
    return blip_stats(delta, dist, band, skip);
  }
  static void accumulate(BlipStats& peak, const BlipStats& b) {
    peak.blip_max = std::max(peak.blip_max, b.blip_max);
    peak.blip_rms = std::max(peak.blip_rms, b.blip_rms);
    peak.background_max = std::max(peak.background_max, b.background_max);
    peak.background_rms = std::max(peak.background_rms, b.background_rms);
  }
  void save_state(std::map<std::string, double>& out) const override {
    for (const auto& [k, v] : fields()) out["blast_probe." + k] = *v;
  }
  void load_state(const std::map<std::string, double>& in) override {
    if (!in.count("blast_probe.samples")) return;
    for (const auto& [k, v] : fields()) {
      const auto it = in.find("blast_probe." + k);
      if (it == in.end()) throw InputError("the blast probe's state in the snapshot lacks 'blast_probe." + k + "'");
      *v = it->second;
    }
  }
  BlipStats peak;
  double shock_error_in = 0.0, shock_error_out = 0.0;
  double samples = 0.0, shock_samples_in = 0.0, shock_samples_out = 0.0;

 private:
  std::vector<std::pair<std::string, double*>> fields() const {
    auto* self = const_cast<BlastProbe*>(this);
    return {{"blip_max", &self->peak.blip_max},
            {"blip_rms", &self->peak.blip_rms},
            {"background_max", &self->peak.background_max},
            {"background_rms", &self->peak.background_rms},
            {"shock_error_in", &self->shock_error_in},
            {"shock_error_out", &self->shock_error_out},
            {"samples", &self->samples},
            {"shock_samples_in", &self->shock_samples_in},
            {"shock_samples_out", &self->shock_samples_out},
            {"next", &self->next_}};
  }
  reference::SedovSolution exact_;
  Vec<D> centre_;
  double radius_, dx_, rho0_, every_, next_ = 0.0;
};

reference::SedovSolution exact_of(const ParamSet& ps, int dim) {
  return {dim, ps.real("gamma"), ps.real("energy"), ps.real("rho0")};
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  setup_sedov(ps, sim, fresh);
  // The probe goes first, so it samples densities that belong to the positions (before a split).
  sim.add_module(std::make_unique<BlastProbe<D>>(exact_of(ps, D), apr_centre0<D>(ps, sim.box), ps.real("apr.radius"),
                                                 1.0 / ps.integer("nx"), ps.real("rho0"), ps.real("t_end") / 200));
  add_apr_module(ps, sim);
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  Measurement m = sedov_profile_metrics(ps, sim);
  auto& r = m.metrics;
  if (const BlastProbe<D>* probe = find_module<BlastProbe>(sim)) {
    r["blip_max"] = probe->peak.blip_max;
    r["blip_rms"] = probe->peak.blip_rms;
    r["background_max"] = probe->peak.background_max;
    r["background_rms"] = probe->peak.background_rms;
    r["blip_samples"] = probe->samples;
    // A side the shock never reached in the sampled time reports NaN, which fails any gate on it.
    const double none = std::numeric_limits<double>::quiet_NaN();
    r["shock_error_in"] = probe->shock_samples_in > 0 ? probe->shock_error_in : none;
    r["shock_error_out"] = probe->shock_samples_out > 0 ? probe->shock_error_out : none;
  }
  double n0 = 1.0;
  for (int k = 0; k < D; ++k) n0 *= ps.integer("nx");
  // Momentum per sum m sqrt(E / M), the blast's speed scale (the ambient sound speed is ~1e-3).
  add_apr_ledger_metrics(sim, std::sqrt(ps.real("energy") / ps.real("rho0")), n0, r);
  return m;
}

RunSpec run(const std::string& label, const std::string& variant, long dim, long nx, const std::string& crossing,
            long levels, std::vector<std::string> extra = {}) {
  // The zone's place and the end time as case_defaults gives them, stated so no default moves a run.
  const bool in = crossing == "in";
  std::vector<std::string> o{"dim=" + std::to_string(dim),          "nx=" + std::to_string(nx),
                             "crossing=" + crossing,                "apr.levels=" + std::to_string(levels),
                             std::string("apr.centre_x=") + (in ? "0.28" : "0.05"), std::string("apr.radius=") + (in ? "0.15" : "0.2"),
                             std::string("t_end=") + (dim == 3 ? "0.045" : "0.087")};
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, variant, static_cast<double>(nx), o};
}

// Per dimension and crossing: the uniform base lattice (the zone's geometry without APR: the
// lattice's own blip), one APR level, and in the longer tiers the uniform lattice with 2x the
// particles (91^2 = 2.02x 64^2; 50^3 = 1.95x 40^3), the resolution the zone has. The 2D APR run
// with global steps beside the default individual ones separates what the steps cost.
std::vector<RunSpec> runs(Tier t) {
  std::vector<RunSpec> v;
  for (const std::string c : {"out", "in"}) {
    v.push_back(run("d2_" + c + "_base", "uniform_2d_" + c, 2, 64, c, 0));
    v.push_back(run("d2_" + c + "_apr", "apr_2d_" + c, 2, 64, c, 1));
    v.push_back(run("d2_" + c + "_apr_global", "apr_2d_global_" + c, 2, 64, c, 1, {"individual_timesteps=false"}));
    v.push_back(run("d3_" + c + "_apr", "apr_3d_" + c, 3, 40, c, 1));
    if (t == Tier::smoke) continue;
    v.push_back(run("d2_" + c + "_base_global", "uniform_2d_global_" + c, 2, 64, c, 0, {"individual_timesteps=false"}));
    v.push_back(run("d2_" + c + "_fine", "uniform_fine_2d_" + c, 2, 91, c, 0));
    v.push_back(run("d3_" + c + "_base", "uniform_3d_" + c, 3, 40, c, 0));
    v.push_back(run("d3_" + c + "_fine", "uniform_fine_3d_" + c, 3, 50, c, 0));
    v.push_back(run("d2_" + c + "_apr_n128", "apr_2d_" + c, 2, 128, c, 1));
    v.push_back(run("d2_" + c + "_base_n128", "uniform_2d_" + c, 2, 128, c, 0));
    if (t == Tier::full) {
      v.push_back(run("d2_" + c + "_apr_n256", "apr_2d_" + c, 2, 256, c, 1));
      v.push_back(run("d2_" + c + "_base_n256", "uniform_2d_" + c, 2, 256, c, 0));
      v.push_back(run("d3_" + c + "_apr_n64", "apr_3d_" + c, 3, 64, c, 1));
      v.push_back(run("d3_" + c + "_base_n64", "uniform_3d_" + c, 3, 64, c, 0));
    }
  }
  return v;
}

}  // namespace

APRSPH_PROBLEM(blast_through_zone) {
  Problem p;
  p.name = "blast_through_zone";
  p.summary = "Sedov blast whose shock leaves (crossing=out) or enters (in) an APR zone, 2D and 3D";
  p.dims = {2, 3};
  p.declare = declare;
  p.dimension_defaults = case_defaults;
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    const double n = std::pow(static_cast<double>(ps.integer("nx")), dim);
    return apr_count_bound(ps, n, n, std::vector<double>(dim, 1.0));
  };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
  p.runs = runs;
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::string noheat = "apr_merge_no_energy_fix", sym = "break_symmetry", nocond = "conductivity_off",
                    nowake = "limiter_no_wake";
  // Regression gates at about 1.3x the measured values (deterministic runs: the same bits with any
  // thread count); conservation gates at round-off.
  p.checks = {
      {"blip_max_d2_out", "blip_max", "d2_out_apr", CheckKind::below, 0.22, 0.0, all,
       "largest |rho - shell mean| / rho0 within 2 h of the boundary, away from the front, at 200 times: measured "
       "0.183 (uniform lattice, the same band: 0.086), bound 1.2x; without the conductivity 0.242, the limiter not waking sleepers 1.05",
       {nocond, nowake}},
      {"blip_rms_d2_out", "blip_rms", "d2_out_apr", CheckKind::below, 0.065, 0.0, all,
       "rms of the same in the band, largest over the run: measured 0.0501 (uniform 0.031), bound 1.3x; without "
       "the conductivity 0.0745, no wake-up 0.546",
       {nocond, nowake}},
      {"blip_max_d2_in", "blip_max", "d2_in_apr", CheckKind::below, 0.128, 0.0, all,
       "the shock entering the zone: measured 0.1036 (uniform 0.073), bound 1.24x; without the conductivity 0.204",
       {nocond}},
      {"blip_max_d3_out", "blip_max", "d3_out_apr", CheckKind::below, 0.066, 0.0, all,
       "3D (40^3), the shock leaving the zone: measured 0.0543 (uniform 0.038), bound 1.22x; without the "
       "conductivity 0.102 (no wake-up gave 0.201 while merges did not wait for their neighbours; 0.054 now, "
       "which energy_d3_out sees instead)",
       {nocond}},
      {"blip_max_d3_in", "blip_max", "d3_in_apr", CheckKind::below, 0.065, 0.0, all,
       "3D, the shock entering: measured 0.0494 (uniform 0.036), bound 1.3x; without the conductivity 0.176",
       {nocond}},
      // The worst particle beyond the band, away from the front (where shell means are no reference):
      // what the band gates cannot see.
      {"background_max_d2_out", "background_max", "d2_out_apr", CheckKind::below, 0.15, 0.0, all,
       "largest |rho - shell mean| / rho0 beyond the band and away from the front, at 200 times: measured 0.117 "
       "(uniform lattice 0.086), bound 1.29x; without the conductivity 0.381, the limiter not waking sleepers 1.43",
       {nocond, nowake}},
      {"background_max_d2_in", "background_max", "d2_in_apr", CheckKind::below, 0.18, 0.0, all,
       "the shock entering the zone, beyond the band: measured 0.145, above the band's 0.104 (uniform lattice "
       "0.086), bound 1.25x; without the conductivity 0.286, no wake-up 2.08",
       {nocond, nowake}},
      {"background_max_d3_out", "background_max", "d3_out_apr", CheckKind::below, 0.048, 0.0, all,
       "3D, beyond the band: measured 0.0371, bound 1.29x; without the conductivity 0.0862",
       {nocond}},
      {"background_max_d3_in", "background_max", "d3_in_apr", CheckKind::below, 0.048, 0.0, all,
       "3D, the shock entering, beyond the band: measured 0.0373, bound 1.29x; without the conductivity 0.128",
       {nocond}},
      {"shock_in_d2_in", "shock_error_in", "d2_in_apr", CheckKind::below, 0.04, 0.0, all,
       "shock radius from the shell-mean peak of the particles in the zone against r_s, largest from r_s = 0.12 on: "
       "measured 0.0289 (uniform lattice, the same particles: 0.035); the peak is found to dr = dx/2, 2 to 3% of "
       "r_s, so the bound allows half a shell more; without the conductivity 0.0514",
       {nocond}},
      {"shock_out_d3_out", "shock_error_out", "d3_out_apr", CheckKind::below, 0.045, 0.0, all,
       "3D, outside the zone once the shock has left it: measured 0.0338, bound half a shell more; without the "
       "conductivity 0.0537",
       {nocond}},
      {"rho_l1_d2_out", "rho_l1", "d2_out_apr", CheckKind::near_baseline, 0.02, 0.3476, all,
       "L1 density error within 1.25 r_s at t_end against the similarity profile: measured 0.3476 (uniform "
       "0.3741, global steps 0.3444; 0.3559 before the forces about new particles were refreshed); a regression "
       "gate within 2%, both ways; a 5% kernel-gradient error gives "
       "+28%, a dropped grad-h term +16%, no conductivity -9%",
       {"kernel_norm", "drop_grad_h", nocond}},
      {"rho_l1_d3_out", "rho_l1", "d3_out_apr", CheckKind::near_baseline, 0.03, 0.4370, all,
       "3D: measured 0.4370 (0.4421 before the forces about new particles were refreshed); within 3%, both ways; "
       "a 5% kernel-gradient error gives +7.6%, a dropped grad-h term +4.3%, no conductivity -18%",
       {"kernel_norm", "drop_grad_h", nocond}},
      {"energy_d2_out", "energy_drift_max", "d2_out_apr", CheckKind::below, 7.8e-4, 0.0, all,
       "total energy with individual steps as the outflow merges: measured 5.98e-4 (uniform 2.78e-4, global "
       "steps 3.15e-4); merges wait for the particles they interact with and the forces about the merged ones are "
       "evaluated again: without it 5.50e-3, the first-order loss of sleeping neighbours kicked by forces from "
       "particles that no longer exist; bound 1.3x; without the wake-up 0.44",
       {"apr_unsynchronised", nowake}},
      {"energy_d2_out_global", "energy_drift_max", "d2_out_apr_global", CheckKind::below, 4.1e-4, 0.0, all,
       "the same with global steps: measured 3.15e-4 (uniform 2.78e-4 with individual steps), bound 1.3x; the "
       "merge without its heat gives 4.66e-4, no conductivity 4.76e-4",
       {noheat, nocond}},
      {"energy_d3_out", "energy_drift_max", "d3_out_apr", CheckKind::below, 6.2e-4, 0.0, all,
       "3D with individual steps: measured 4.74e-4 (7.20e-3 with unsynchronised events), bound 1.3x; without the "
       "wake-up 0.14",
       {"apr_unsynchronised", nowake}},
      {"momentum_d3_out", "momentum_drift_max", "d3_out_apr", CheckKind::below, 3e-5, 0.0, all,
       "momentum with individual steps as the outflow merges, largest over the run: measured 2.47e-5 of sum m "
       "(|v| + c_s) (global steps: round-off; 1.96e-5 with unsynchronised events, 4.1e-6 when merges also wait "
       "for the second ring), bound 1.21x; without the wake-up 1.2e-2",
       {nowake}},
      {"ledger_energy_d2_out", "ledger_energy", "d2_out_apr", CheckKind::conservation_bound, 1e-13, 0.0, all,
       "the merges change kinetic + thermal only by round-off (the merge heats by mu/2 |dv|^2): measured 8.6e-16",
       {noheat}},
      {"ledger_energy_d3_out", "ledger_energy", "d3_out_apr", CheckKind::conservation_bound, 1e-13, 0.0, all,
       "3D: measured 6.3e-16", {noheat}},
      {"momentum_d2_out_global", "momentum_drift_max", "d2_out_apr_global", CheckKind::conservation_bound, 1e-12, 0.0,
       all, "momentum with global steps through splits and merges, largest over the run: measured 2.9e-17", {sym}},
      {"momentum_d2_in_global", "momentum_drift_max", "d2_in_apr_global", CheckKind::conservation_bound, 1e-12, 0.0,
       all, "the shock entering: measured 1.7e-17", {sym}},
      invariant_check("mass", "d2_out_apr", all,
                      "every particle's mass times 2^level is the lattice mass, exactly, through the splits and "
                      "merges: 0 violations",
                      {"apr_child_mass"}),
      invariant_check("ids", "d2_in_apr", all, "IDs unique through the splits: 0 duplicates", {"apr_duplicate_id"}),
  };
  return p;
}
