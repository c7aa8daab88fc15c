// How strong SPH's dissipation is, measured where the shock-tube errors cannot tell (a factor of 2
// in the viscosity or the conductivity, or sqrt(gamma - 1) on the sound speed in the signal
// velocity, moves Sod's L1 errors by less than their headroom). Scenes of the catalogue:
// - damping: the linear sound wave with constant alpha (switch off, conductivity off) decays at the
//   rate of the viscosity's continuum limit, Gamma = (3/4) nu k^2 with nu = alpha c h (d+1) <q> /
//   (2 d (d+2)) (reference/analytic/sph_viscosity.hpp: Murray 1996; Lodato & Price 2010, sec. 3;
//   Monaghan 2005, sec. 4.3), fitted from the velocity mode before every step, 1D and 3D;
// - switch_wave: the same wave with the Cullen & Dehnen (2010) switch: alpha stays at alpha_min;
// - shock: the Sod tube (1D): the shock's width in smoothing lengths, alpha at alpha_min through the
//   rarefaction fan, near alpha_max at the shock, and its decay behind the shock on the stated time
//   scale tau = h / (sigma c) (Cullen & Dehnen 2010, sec. 3; Price et al. 2018 eq. 46), read from
//   the alpha profile: a particle at x behind the shock was shocked (x_s - x) / (S - v*) ago;
// - contact: a contact at rest in pressure equilibrium (density ratio 4): at t = 0 the gas is at
//   rest, so du/dt is the artificial conductivity alone (Price 2008), whose heat flux into the dense
//   side is compared with the term evaluated independently pair by pair (metrics/dissipation.hpp);
// - blast: the Sedov blast (3D) started with alpha_min everywhere: the switch must raise alpha ahead
//   of the shock and let it decay in the hot interior.
#include <algorithm>
#include <cmath>
#include <memory>

#include "reference/analytic/riemann.hpp"
#include "reference/analytic/sedov.hpp"
#include "reference/analytic/sph_viscosity.hpp"
#include "verification/metrics/dissipation.hpp"
#include "verification/problem.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/scene.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  declare_scene_params(p, "sound_wave", {"sound_wave", "sod_shock", "sedov_blast"});
  p.declare("analysis", std::string("damping"), "what is measured (see the problem's narrative)",
            ParamSet::one_of({"damping", "switch_wave", "shock", "contact", "blast"}));
  p.set_default("t_end", 1.0);
  p.set_default("n_snapshots", 0L);
}

// The run's companion state: before every step of a wave, its velocity mode (for the decay rate)
// and the largest alpha anywhere; and the metrics kept across measurement times (extremes).
template <int D>
class DissipationProbe : public StepModule<D> {
 public:
  explicit DissipationProbe(bool wave) : wave_(wave) {}
  const char* name() const override { return "dissipation_probe"; }
  bool observer() const override { return true; }
  // The wave's mode at every step is not in a snapshot: a resumed run could not fit its decay.
  bool restartable() const override { return false; }
  void before_step(Simulation<D>& sim) override {
    if (wave_) sample(sim);
  }
  void sample(const Simulation<D>& sim) const {
    if (!times.empty() && times.back() >= sim.time) return;
    times.push_back(sim.time);
    log_amplitude.push_back(std::log(std::abs(velocity_mode(sim.particles, sim.box.lo[0], sim.box.length(0)))));
    for (double a : sim.particles.alpha) alpha_peak = std::max(alpha_peak, a);
  }
  // Keeps the larger (or smaller) of v and the value kept under `name`.
  void keep(const std::string& name, double v, bool larger) const {
    const auto it = kept.find(name);
    if (it == kept.end() || (larger ? v > it->second : v < it->second) || std::isnan(it->second)) kept[name] = v;
  }
  mutable std::vector<double> times, log_amplitude;
  mutable double alpha_peak = 0.0;
  mutable Metrics kept;

 private:
  bool wave_;
};

std::vector<double> measure_times(const ParamSet& ps) {
  const std::string& a = ps.text("analysis");
  const double t = ps.real("t_end");
  if (a == "shock") return {0.5 * t, 0.75 * t, t};
  if (a == "contact") return {0.0, t};
  return {t};
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  setup_scene(make_scene(ps), sim, fresh);
  sim.add_module(std::make_unique<DissipationProbe<D>>(ps.text("scene") == "sound_wave"));
}

template <int D>
void measure_wave(const ParamSet& ps, const Simulation<D>& sim, const DissipationProbe<D>& probe, Metrics& m) {
  probe.sample(sim);
  const LineFit f = fit_line(probe.times, probe.log_amplitude);
  const Scene scene = make_scene(ps);
  double h = 0.0, c = 0.0;
  const auto& p = sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i) h += p.h[i], c += particle_sound_speed(sim.hydro.eos, p, i, p.u[i]);
  h /= static_cast<double>(p.size());
  c /= static_cast<double>(p.size());
  const double k = 2.0 * M_PI / sim.box.length(0);
  const double expected = reference::av_sound_damping_rate(scene.params.text("kernel"), D, sim.hydro.alpha_max, c, h, k);
  const double dx = sim.box.length(0) / static_cast<double>(scene.params.integer("nx"));
  m["damping_rate"] = -f.slope;
  m["damping_rate_expected"] = expected;
  m["damping_rate_lattice"] =
      reference::av_sound_damping_rate_lattice(scene.params.text("kernel"), D, sim.hydro.alpha_max, c, h, k, dx);
  m["damping_ratio"] = -f.slope / expected;
  m["damping_fit_rms"] = f.rms;
  m["kh"] = k * h;
  m["alpha_peak"] = probe.alpha_peak;
}

// Alpha profile of the Sod tube against the exact solution's waves at this time; keeps, over the
// measurement times, the largest alpha in the fan, the smallest peak at the shock, the extremes of
// the shock width, and the decay ratio of the last (longest) post-shock region.
template <int D>
void measure_shock(const ParamSet& ps, const Simulation<D>& sim, const DissipationProbe<D>& probe, Metrics& m) {
  const Scene scene = make_scene(ps);
  const ParamSet& sp = scene.params;
  const double gamma = sp.real("gamma");
  const reference::RiemannSolution exact({sp.real("rho_l"), 0.0, sp.real("p_l")}, {sp.real("rho_r"), 0.0, sp.real("p_r")},
                                         gamma, 0.0);
  const std::vector<double> s = exact.wave_speeds();  // fan head, fan tail, contact, shock
  const double t = sim.time, x_head = s[0] * t, x_tail = s[1] * t, x_contact = s[2] * t, x_shock = s[3] * t;
  const auto& p = sim.particles;
  const double mass = p.mass[0], h_fact = sim.hydro.h_fact;
  auto h_of = [&](double rho) { return h_fact * std::pow(mass / rho, 1.0 / D); };
  const double rho_post = exact.rho_star_right(), rho_pre = sp.real("rho_r");
  const double h_post = h_of(rho_post), h_shock = 0.5 * (h_of(rho_pre) + h_post);
  const double h_left = h_of(sp.real("rho_l")), h_tail = h_of(exact.rho_star_left());
  const double c_post = std::sqrt(gamma * exact.p_star() / rho_post);
  double fan = 0.0, peak = 0.0;
  std::vector<std::pair<double, double>> profile;
  std::vector<double> since, log_alpha;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const double x = p.pos[i][0];
    profile.push_back({x, p.rho[i]});
    if (x > x_head + 3.0 * h_left && x < x_tail - 3.0 * h_tail) fan = std::max(fan, p.alpha[i]);
    if (std::abs(x - x_shock) < 3.0 * h_shock) peak = std::max(peak, p.alpha[i]);
    // Behind the shock, clear of it and of the contact: time since the shock passed.
    if (x > x_contact + 5.0 * h_post && x < x_shock - 4.0 * h_post && p.alpha[i] > 0.0) {
      since.push_back((x_shock - x) / (s[3] - s[2]));
      log_alpha.push_back(std::log(p.alpha[i]));
    }
  }
  const double width = jump_width(profile, rho_pre, rho_post, x_shock + 6.0 * h_shock, x_contact) / h_shock;
  const LineFit f = fit_line(since, log_alpha);
  probe.keep("alpha_fan_max", fan, true);
  probe.keep("alpha_shock_peak_min", peak, false);
  probe.keep("shock_width_h_max", width, true);
  probe.keep("shock_width_h_min", width, false);
  for (const char* k : {"alpha_fan_max", "alpha_shock_peak_min", "shock_width_h_max", "shock_width_h_min"})
    m[k] = probe.kept.at(k);
  m["shock_width_h"] = width;
  // sigma_meas = h / (c tau), tau = -1 / slope, against the switch's alpha_decay.
  m["alpha_decay_ratio"] = -f.slope * h_post / (c_post * sim.hydro.alpha_decay);
  m["alpha_decay_fit_rms"] = f.rms;
}

template <int D>
void measure_contact(const Simulation<D>& sim, int k, const DissipationProbe<D>& probe, Metrics& m) {
  const auto& p = sim.particles;
  if (k == 0) {
    const std::vector<double> du = conduction_rates(p, sim.box, sim.hydro.eos, kernels::kernel_name(sim.hydro.kernel),
                                                    sim.hydro.alpha_u);
    double run = 0.0, expected = 0.0, worst = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      scale = std::max(scale, std::abs(du[i]));
      worst = std::max(worst, std::abs(p.dudt[i] - du[i]));
      if (p.fixed[i] || p.pos[i][0] >= 0.0) continue;
      run += p.mass[i] * p.dudt[i];
      expected += p.mass[i] * du[i];
    }
    m["conduction_flux"] = run;
    m["conduction_flux_expected"] = expected;
    m["conduction_ratio"] = run / expected;
    m["conduction_max_rel"] = worst / scale;
    for (const char* name : {"conduction_flux", "conduction_flux_expected", "conduction_ratio", "conduction_max_rel"})
      probe.kept[name] = m[name];
  }
  // The heat the dense side has received since t = 0, relative to its thermal energy.
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e += p.pos[i][0] < 0.0 ? p.mass[i] * p.u[i] : 0.0;
  if (k == 0) probe.kept["thermal_dense_start"] = e;
  for (const auto& [name, v] : probe.kept) m[name] = v;
  m["thermal_dense_change"] = e / probe.kept.at("thermal_dense_start") - 1.0;
}

template <int D>
void measure_blast(const ParamSet& ps, const Simulation<D>& sim, Metrics& m) {
  const Scene scene = make_scene(ps);
  const reference::SedovSolution exact(D, scene.params.real("gamma"), scene.params.real("energy"),
                                       scene.params.real("rho0"));
  const double r_s = exact.shock_radius(sim.time);
  const auto& p = sim.particles;
  double front = 0.0, inner = 0.0;
  long n_inner = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.pos[i].norm();
    if (r > 0.8 * r_s && r < 1.2 * r_s) front = std::max(front, p.alpha[i]);
    if (r < 0.5 * r_s) inner += p.alpha[i], ++n_inner;
  }
  m["alpha_front_max"] = front;
  m["alpha_interior_mean"] = n_inner ? inner / static_cast<double>(n_inner) : NAN;
  m["shock_radius_exact"] = r_s;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int k) {
  const DissipationProbe<D>& probe = *find_module<DissipationProbe>(sim);
  Measurement m;
  const std::string& a = ps.text("analysis");
  if (a == "damping" || a == "switch_wave") measure_wave(ps, sim, probe, m.metrics);
  else if (a == "shock") measure_shock(ps, sim, probe, m.metrics);
  else if (a == "contact") measure_contact(sim, k, probe, m.metrics);
  else measure_blast(ps, sim, m.metrics);
  return m;
}

RunSpec run(const std::string& label, const std::string& scene, const std::string& analysis, long dim,
            const std::string& set, std::vector<std::string> more = {}) {
  RunSpec r{label, analysis + "_" + std::to_string(dim) + "d", 0.0,
            {"scene=" + scene, "analysis=" + analysis, "dim=" + std::to_string(dim), "scene_set=" + set}};
  r.overrides.insert(r.overrides.end(), more.begin(), more.end());
  return r;
}

std::vector<RunSpec> runs(Tier) {
  // Constant alpha = 1 without conductivity: the viscosity alone damps the wave.
  const std::vector<std::string> constant_alpha{"viscosity_switch=false", "alpha_max=1", "alpha_u=0"};
  std::vector<std::string> wave_1d = constant_alpha, wave_3d = constant_alpha;
  wave_1d.push_back("t_end=2");
  wave_3d.push_back("t_end=1");
  return {run("damping_d1_n64", "sound_wave", "damping", 1, "nx=64", wave_1d),
          run("damping_d3_n32", "sound_wave", "damping", 3, "nx=32;n_transverse=8", wave_3d),
          run("switch_wave_d1_n64", "sound_wave", "switch_wave", 1, "nx=64", {"t_end=1"}),
          run("shock_d1_n256", "sod_shock", "shock", 1, "nx=256;alpha_start=alpha_min", {"t_end=0.2"}),
          run("contact_d1_n256", "sod_shock", "contact", 1, "nx=256;rho_r=0.25;p_r=1", {"t_end=0.1"}),
          run("blast_d3_n16", "sedov_blast", "blast", 3, "nx=16;alpha_start=alpha_min", {"t_end=0.04"})};
}

}  // namespace

APRSPH_PROBLEM(dissipation) {
  Problem p;
  p.name = "dissipation";
  p.summary = "strength of viscosity, conductivity and the switch: wave damping, shock width, alpha profiles";
  p.declare = declare;
  p.particle_estimate = [](const ParamSet& ps, int) { return scene_particle_estimate(ps); };
  p.measure_times = measure_times;
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string half = "viscosity_half", sig = "signal_speed_gamma", off = "no_viscosity_switch",
                    sign = "switch_source_sign";
  p.checks = {
      {"damping_d1", "damping_ratio", "damping_d1_n64", CheckKind::near_baseline, 0.10, 1.0, st,
       "decay rate of the wave's velocity mode (fitted over two periods, before every step) over the continuum "
       "rate (3/4) nu k^2, nu = alpha c h (d+1) <q> / (2d(d+2)) (the quintic: 0.1897 alpha c h in 1D): measured "
       "0.940; the lattice's force at t = 0 gives exactly the lattice sum (1.024x the continuum), and the "
       "settled rate falls O(k h) below it as the one-sided viscosity drives the wave's harmonics (0.896, "
       "0.940, 0.969 at k h 0.20, 0.10, 0.05); bound 10%; half the viscosity gives 0.485, c sqrt(gamma - 1) in "
       "the signal speed 0.776",
       {half, sig}},
      {"damping_d3", "damping_ratio", "damping_d3_n32", CheckKind::near_baseline, 0.15, 1.0, st,
       "3D (nu = 0.1466 alpha c h for the quintic), k h = 0.196: measured 0.905, the same O(k h) deficit as "
       "1D at that k h (0.896); bound 15%; half the viscosity gives 0.464, c sqrt(gamma - 1) 0.746",
       {half, sig}},
      {"alpha_smooth_wave", "alpha_peak", "switch_wave_d1_n64", CheckKind::below, 1e-4, 0.0, st,
       "Cullen & Dehnen (2010, sec. 3): a smooth wave does not trigger the switch, alpha stays at alpha_min = 0: "
       "largest alpha of any particle before any step, measured 9.7e-7 (h^2 A / c^2 ~ (k h)^2 omega dv / c ~ "
       "1e-6 for this 1e-4 wave); bound 1e-4; without the switch 1",
       {off}},
      {"alpha_fan", "alpha_fan_max", "shock_d1_n256", CheckKind::below, 0.05, 0.0, st,
       "alpha inside the rarefaction fan (3 h from its head and tail), largest over t = 0.1, 0.15, 0.2, starting "
       "from alpha_min: measured 7.0e-3 (the fan's -d(div v)/dt ~ 1/t^2 gives alpha_loc ~ (h / c t)^2); "
       "bound 0.05; without the switch 1",
       {off}},
      {"alpha_at_shock", "alpha_shock_peak_min", "shock_d1_n256", CheckKind::above, 0.15, 0.0, st,
       "the switch raises alpha at the shock (peak within 3 h of it), smallest over the three times: measured "
       "0.227 for this Mach 1.75 shock (alpha_loc = h^2 A / (h^2 A + c^2) with A ~ dv S / (4 h)^2 is a few "
       "tenths; in the cold Sedov upstream it reaches 0.99); bound 0.15; a source with the wrong sign "
       "(expansions) gives 0.089",
       {sign}},
      {"alpha_decay", "alpha_decay_ratio", "shock_d1_n256", CheckKind::near_baseline, 0.2, 1.0, st,
       "decay behind the shock: ln alpha against the time since the shock passed, (x_s - x) / (S - v*), fitted "
       "between the contact and the shock at t = 0.2, over the stated rate sigma c / h (sigma = 0.1; Price et al. "
       "2018 eq. 46): measured 0.91; bound 20%; without the switch alpha does not decay (0)",
       {off}},
      {"shock_width_max", "shock_width_h_max", "shock_d1_n256", CheckKind::near_baseline, 0.05, 3.70, st,
       "10-90% width of the shock's density rise in mean pre/post-shock smoothing lengths, largest over the three "
       "times: measured 3.72 (3.67-3.72); a regression gate at +-5% of 3.70 (deterministic run); alpha_max "
       "everywhere gives 4.77, a 5% kernel-gradient error 4.03",
       {off, "kernel_norm"}},
      {"shock_width_min", "shock_width_h_min", "shock_d1_n256", CheckKind::near_baseline, 0.05, 3.70, st,
       "the same width, smallest over the three times: measured 3.67; alpha_max everywhere gives 4.67",
       {off}},
      {"conduction_rate", "conduction_ratio", "contact_d1_n256", CheckKind::near_baseline, 1e-9, 1.0, st,
       "heat flux into the dense side of a contact at rest (density ratio 4, one pressure) at t = 0, where du/dt "
       "is the conductivity alone, over Price (2008)'s term evaluated pair by pair by brute force with the "
       "reference kernels: measured 1 (to the last bit); bound: round-off; twice the conductivity gives 2, a 5% "
       "kernel-gradient error 1.05",
       {"conductivity_double", "kernel_norm"}},
      {"alpha_blast_front", "alpha_front_max", "blast_d3_n16", CheckKind::above, 0.8, 0.0, st,
       "Sedov blast started at alpha_min: alpha within 0.8-1.2 r_s at t = 0.04, where cold gas meets the shock "
       "(c ~ 1e-3, so h^2 A >> c^2): measured 0.993 (near alpha_max = 1); bound 0.8; a source with the wrong sign "
       "gives 0.333",
       {sign}},
      {"alpha_blast_interior", "alpha_interior_mean", "blast_d3_n16", CheckKind::below, 0.4, 0.0, st,
       "mean alpha inside r_s / 2, hot gas shocked early whose alpha decays on h / (0.1 c): measured 0.271; "
       "bound 1.48x; without the switch 1",
       {off}},
  };
  return p;
}
