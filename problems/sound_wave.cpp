// Travelling linear sound wave in a periodic box (amplitude 1e-4 of the background, adiabatic
// gamma = 5/3), along x in 1D/2D/3D, judged against the analytic wave (linearised Euler
// equations) and against the semi-discrete SPH dispersion relation of the lattice, so the
// scheme's own phase error is told apart from a bug. SPH's known failings here: the kernel bias
// of the lattice density (removed by measuring dRho against the mean particle density), phase
// error from the discrete dispersion, and damping by artificial viscosity/conductivity when the
// switch is absent (Price 2012, J. Comp. Phys. 231, 759, sec. 6; Dehnen & Aly 2012).
// APR variants send the same wave through a fixed refinement zone (one or three levels, refine or
// derefine): the continuum has no interface there, so any left-going wave is reflection made by
// the resolution jump (measured from the Riemann invariants, metrics/wave_split.hpp), the
// right-going amplitude after the crossing is the transmission, and the deviation from the
// analytic wave in a +-2h band about the boundaries is the blip (Nealon & Price 2025, sec. 5).
// The zone's own split noise (a percent of rho, several hundred times this wave) would swamp
// the invariants, so a twin of the run, the same zone in gas at rest stepped in lockstep
// (setup/rest_twin.hpp), is subtracted from them; the raw values are kept as *_raw.
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <memory>

#include "reference/analytic/sound_wave.hpp"
#include "reference/analytic/sph_dispersion.hpp"
#include "verification/metrics/apr_blip.hpp"
#include "verification/metrics/fourier.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/metrics/wave_split.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/lattice.hpp"
#include "verification/setup/rest_twin.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

constexpr double kTwoPi = 6.283185307179586;

void declare(ParamSet& p) {
  p.declare("nx", 64L, "particles per wavelength (the box is one wavelength long)", ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("n_transverse", 8L, "lattice rows across y and z in 2D/3D", ParamSet::in_range(1, kMaxLatticeCount));
  p.declare("amplitude", 1e-4, "relative density amplitude", ParamSet::in_range(1e-12, 0.1));
  p.declare("rho0", 1.0, "background density", ParamSet::greater_than(0.0));
  p.declare("cs0", 1.0, "background sound speed", ParamSet::greater_than(0.0));
  p.set_default("gamma", 5.0 / 3.0);
  // A 1e-4 wave needs the h-rho relation far tighter than the wave: the residual shows up as dRho.
  p.set_default("h_tolerance", 1e-10);
  p.set_default("t_end", 1.0);  // one period for the default sound speed
  p.set_default("n_snapshots", 0L);
  declare_apr_params(p, 0, 0.25, 0.5);  // off by default; the zone spans the middle half
}

reference::SoundWave wave_of(const ParamSet& ps) {
  reference::SoundWaveParams w;
  w.rho0 = ps.real("rho0");
  const double gamma = ps.real("gamma");
  const double c = ps.real("cs0");
  w.isothermal = ps.text("eos") == "isothermal";
  w.gamma = gamma;
  w.p0 = w.rho0 * c * c / (w.isothermal ? 1.0 : gamma);
  w.amplitude = ps.real("amplitude");
  w.wavenumber = kTwoPi;  // box length 1
  return reference::SoundWave(w);
}

std::vector<double> measure_times(const ParamSet& ps) {
  // Measured after one period and at t_end (when that is later).
  const double period = 1.0 / ps.real("cs0");
  const double t_end = ps.real("t_end");
  std::vector<double> t;
  if (t_end > period * (1 + 1e-9)) t.push_back(period);
  t.push_back(t_end);
  return t;
}

// The wave on a cubic lattice (lattice at rest for amp = 0).
template <int D>
void fill_wave(const ParamSet& ps, Simulation<D>& sim, double amp) {
  const long nx = ps.integer("nx"), nt = ps.integer("n_transverse");
  const double dx = 1.0 / nx;
  const auto wave = wave_of(ps);
  const double rho0 = ps.real("rho0");
  const double c = wave.sound_speed(), gamma = ps.real("gamma");
  const double p0 = ps.text("eos") == "isothermal" ? rho0 * c * c : rho0 * c * c / gamma;
  const double u0 = p0 / ((gamma - 1.0) * rho0);
  double vol = 1.0;
  for (int k = 1; k < D; ++k) vol *= sim.box.length(k);
  std::array<int, D> n;
  n.fill(static_cast<int>(nt));
  n[0] = static_cast<int>(nx);
  long count = 1;
  for (int k = 0; k < D; ++k) count *= n[k];
  const double m = rho0 * vol / count;
  const double h = sim.hydro.h_fact * dx;
  lattice_points<D>(Vec<D>::Zero(), n, regular_spacing<D>(dx, false), false, [&](const Vec<D>& x0) {
    // Displacement xi = -(A/k) sin(k x0) gives rho = rho0 (1 + A cos(k x0)) to first order.
    Vec<D> x = x0;
    x[0] -= amp / kTwoPi * std::sin(kTwoPi * x0[0]);
    Vec<D> v = Vec<D>::Zero();
    v[0] = amp * c * std::cos(kTwoPi * x0[0]);
    const double u = u0 * (1.0 + (gamma - 1.0) * amp * std::cos(kTwoPi * x0[0]));
    sim.particles.append(x, v, m, h, u);
    sim.particles.alpha.back() = sim.hydro.alpha_min;
  });
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const long nx = ps.integer("nx"), nt = ps.integer("n_transverse");
  const double dx = 1.0 / nx;
  sim.box.lo = Vec<D>::Zero();
  sim.box.hi = Vec<D>::Constant(nt * dx);
  sim.box.hi[0] = 1.0;
  sim.box.periodic.fill(true);
  if (fresh) fill_wave(ps, sim, ps.real("amplitude"));
  if (!apr_on(ps)) return;
  // The probe (before the Apr module, so it sees densities of the current positions) keeps the
  // peak blip over every step against the analytic wave about rho0.
  const Box<D> box = sim.box;
  const auto wave = wave_of(ps);
  const double rho0 = ps.real("rho0");
  sim.add_module(std::make_unique<BlipProbe<D>>(
      [ps, box](double t) { return apr_centre_at<D>(ps, box, t); }, apr_radii(ps),
      [wave, rho0](const Vec<D>& x, double t) { return rho0 + wave.density_perturbation({x[0], 0.0, 0.0}, t); }));
  add_apr_module(ps, sim);
  // The same zone in gas at rest, for subtracting APR's own noise from the invariants. The twin
  // is not in the snapshot: on a restart it starts again from t = 0 and catches up in its own
  // steps, so a restarted APR run is not bit-identical to an uninterrupted one.
  auto twin = make_twin(sim);
  fill_wave(ps, *twin, 0.0);
  add_apr_module(ps, *twin);
  twin->initialise();
  sim.add_module(std::make_unique<RestTwin<D>>(std::move(twin)));
}

// Phase speed of the lattice's wave over c (semi-discrete grad-h SPH dispersion relation).
double dispersion_ratio(const ParamSet& ps, int dim) {
  reference::SphDispersionParams dp;
  dp.kernel = ps.text("kernel");
  dp.dim = dim;
  dp.h_fact = ps.real("h_fact");
  dp.gamma = ps.text("eos") == "isothermal" ? 1.0 : ps.real("gamma");
  return reference::sph_phase_speed_ratio(dp, static_cast<double>(ps.integer("nx")));
}

// Relative density about the volume-weighted mean SPH density and dv/c per particle, split into
// the right- and left-going invariants (fundamental mode, binned on the coarse spacing).
template <int D>
WaveSplit invariants(const ParamSet& ps, const Simulation<D>& sim, std::vector<double>* x_out = nullptr,
                     std::vector<double>* drho_out = nullptr, double* rho_bar_out = nullptr) {
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  // Background: the mean SPH density of the lattice (the kernel bias is ~1e-3 and would swamp a
  // 1e-4 wave; the mean of a sinusoid over whole wavelengths is zero). Volume-weighted, sum m /
  // sum (m / rho), so that a refined zone (more, lighter particles) does not weigh more.
  double mass = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < n; ++i) mass += p.mass[i], volume += p.mass[i] / p.rho[i];
  const double rho_bar = mass / volume;
  // The lattice's own acoustic eigenvector has dv = c_sph drho / rho0 (c_sph: the phase speed of
  // the semi-discrete dispersion relation); with the continuum c a uniform run would show a
  // spurious left-going part of (c_sph / c - 1) / 2, 1e-3 at 64 per wavelength.
  const double c = wave_of(ps).sound_speed() * dispersion_ratio(ps, D);
  std::vector<double> x(n), drho(n), dv(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = p.pos[i][0];
    drho[i] = p.rho[i] / rho_bar - 1.0;
    dv[i] = p.vel[i][0] / c;
  }
  // Bins of the coarsest spacing: a derefined zone would leave finer bins empty (counted as 0).
  long nbins = ps.integer("nx");
  if (apr_on(ps) && ps.text("apr.mode") == "derefine") nbins >>= ps.integer("apr.levels");
  const WaveSplit w = split_waves(x, drho, dv, 0.0, 1.0, static_cast<int>(std::max(4L, nbins)), 1);
  if (x_out) *x_out = std::move(x);
  if (drho_out) *drho_out = std::move(drho);
  if (rho_bar_out) *rho_bar_out = rho_bar;
  return w;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int k) {
  const auto wave = wave_of(ps);
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  const double amp = ps.real("amplitude");
  const std::string suffix = (k == 0 && measure_times(ps).size() > 1) ? "_p1" : "";
  std::vector<double> x, drho;
  double rho_bar = 0.0;
  const WaveSplit w = invariants(ps, sim, &x, &drho, &rho_bar);
  std::vector<double> drho_ref(n), ref_density(n);
  for (std::size_t i = 0; i < n; ++i) {
    drho_ref[i] = wave.density_perturbation({x[i], 0.0, 0.0}, sim.time) / ps.real("rho0");
    ref_density[i] = rho_bar * (1.0 + drho_ref[i]);
  }
  const Norms e = error_norms(drho, drho_ref);
  FourierMode mode = binned_mode(x, drho, 0.0, 1.0, static_cast<int>(ps.integer("nx")), 1);
  // With APR the twin's (the zone in gas at rest) response is subtracted: as complex amplitudes
  // for the modes, and per particle (matched by id: the same lattice splits into the same ids).
  const RestTwin<D>* twin = find_module<RestTwin>(sim);
  WaveSplit rest;
  Measurement m;
  if (twin) {
    std::vector<double> x_r, drho_r;
    const Simulation<D>& ts = twin->at(sim.time);
    rest = invariants(ps, ts, &x_r, &drho_r);
    m.metrics["amplitude_ratio_raw" + suffix] = mode.amplitude / amp;
    const std::complex<double> net = w.right.coefficient() + w.left.coefficient() - rest.right.coefficient() -
                                     rest.left.coefficient();
    mode.amplitude = std::abs(net);
    mode.phase = -std::arg(net);
    std::map<ParticleId, double> by_id;
    for (std::size_t i = 0; i < ts.particles.size(); ++i) by_id[ts.particles.id[i]] = drho_r[i];
    std::vector<double> d_net(n);
    std::vector<char> matched(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = by_id.find(p.id[i]);
      if (it != by_id.end()) d_net[i] = drho[i] - it->second, matched[i] = 1;
    }
    m.metrics["rho_l1_net_over_amp" + suffix] = error_norms(d_net, drho_ref, matched).l1 / amp;
    m.metrics["unmatched_particles" + suffix] = static_cast<double>(n - std::count(matched.begin(), matched.end(), 1));
  }
  const double omega_t = kTwoPi * wave.sound_speed() * sim.time;
  const double ratio = dispersion_ratio(ps, D);
  // Phase speed from the travelled phase: phase = omega_meas t (mod 2 pi); the error is small, so
  // the measured phase is taken on the branch nearest the continuum one.
  const double dphi = std::remainder(mode.phase - omega_t, kTwoPi);
  const double c_ratio = omega_t > 0 ? 1.0 + dphi / omega_t : 1.0;
  m.metrics["rho_l1_over_amp" + suffix] = e.l1 / amp;
  m.metrics["rho_linf_over_amp" + suffix] = e.linf / amp;
  m.metrics["amplitude_ratio" + suffix] = mode.amplitude / amp;
  m.metrics["amplitude_loss" + suffix] = 1.0 - mode.amplitude / amp;
  m.metrics["phase_error" + suffix] = std::abs(c_ratio - 1.0);
  m.metrics["phase_error_discrete" + suffix] = std::abs(c_ratio / ratio - 1.0);
  m.metrics["dispersion_ratio"] = ratio;
  // Reflection and transmission: the fundamental of the left- and right-going invariants over the
  // amplitude sent (in a uniform run L is round-off and dispersion). With APR the twin's (the zone
  // in gas at rest) invariants are subtracted as complex amplitudes; the raw ones are kept too.
  m.metrics["reflection" + suffix] = w.left.amplitude / amp;
  m.metrics["transmission" + suffix] = w.right.amplitude / amp;
  if (twin) {
    m.metrics["reflection_raw" + suffix] = w.left.amplitude / amp;
    m.metrics["transmission_raw" + suffix] = w.right.amplitude / amp;
    m.metrics["reflection" + suffix] = std::abs(w.left.coefficient() - rest.left.coefficient()) / amp;
    m.metrics["transmission" + suffix] = std::abs(w.right.coefficient() - rest.right.coefficient()) / amp;
    m.metrics["transmission_loss" + suffix] = 1.0 - m.metrics["transmission" + suffix];
    m.metrics["noise_mode_over_amp" + suffix] = std::max(rest.left.amplitude, rest.right.amplitude) / amp;
  }
  if (apr_on(ps)) {
    const auto ref = [&](const Vec<D>& xi, double t) {
      return rho_bar * (1.0 + wave.density_perturbation({xi[0], 0.0, 0.0}, t) / ps.real("rho0"));
    };
    const BlipStats b = boundary_blip<D>(p, sim.box, apr_centre_at<D>(ps, sim.box, sim.time), apr_radii(ps), ref,
                                         sim.time);
    const BlipProbe<D>* probe = find_module<BlipProbe>(sim);
    m.metrics["blip_max" + suffix] = std::max(b.blip_max, probe ? probe->peak.blip_max : 0.0);
    m.metrics["blip_max_now" + suffix] = b.blip_max;
    m.metrics["background_max" + suffix] = b.background_max;
    // The worst particle anywhere, in the band or beyond it, at any step.
    m.metrics["rho_dev_max" + suffix] =
        std::max({b.blip_max, b.background_max, probe ? probe->peak.blip_max : 0.0,
                  probe ? probe->peak.background_max : 0.0});
  }
  m.datasets["ReferenceDensity"] = ref_density;
  m.rechecks.push_back({"rho_l1_over_amp" + suffix, "mean_abs_diff", "Density", "ReferenceDensity", rho_bar * amp, true});
  return m;
}

RunSpec run(long dim, long nx, double periods = 1.0) {
  const std::string label = "d" + std::to_string(dim) + "_n" + std::to_string(nx) + (periods > 1 ? "_p5" : "");
  return {label, "uniform_" + std::to_string(dim) + "d" + (periods > 1 ? "_p5" : ""), static_cast<double>(nx),
          {"dim=" + std::to_string(dim), "nx=" + std::to_string(nx), "t_end=" + std::to_string(periods)}};
}

// The wave through a fixed zone at x = 0.5 (radius 0.25: entered at x = 0.25, left at 0.75); in
// 2D/3D a disc (sphere) about the box centre, crossed by the plane wave. There the twin does not
// cancel the noise after one period (reflection ~0.95, transmission ~2): the 2D particle noise
// is chaotic, so run and twin drift apart (a 1e-12 wave leaves them 2e-4 apart in rho after one
// period, against 1e-11 in 1D; at t = 0.1 the subtraction still works, reflection 0.012). The
// 2D/3D values are reported, not checked.
RunSpec apr_run(long dim, long nx, long levels, const std::string& mode, double periods = 1.0) {
  RunSpec r = run(dim, nx, periods);
  const std::string tag = "_apr_l" + std::to_string(levels) + (mode == "derefine" ? "_deref" : "");
  r.label += tag;
  r.variant = "apr" + tag.substr(4) + "_" + std::to_string(dim) + "d" + (periods > 1 ? "_p5" : "");
  r.overrides.push_back("apr.levels=" + std::to_string(levels));
  r.overrides.push_back("apr.mode=" + mode);
  // 2D/3D: a square (cubic) box, so the disc (sphere) fits the periodic width.
  if (dim > 1) r.overrides.push_back("n_transverse=" + std::to_string(nx));
  return r;
}

// Five periods at amplitude 1e-4 (d1_n64_p5_apr_l1) give reflection 8.5e-2 and transmission 1.03,
// and neither is reflection: the twin's subtraction of the noise fails there, run and twin
// decorrelate. The residual left-going fundamental is 3.6e-6, 8.5e-6 and 2.7e-5 of rho at amplitudes
// 1e-5, 1e-4 and 1e-3, not proportional to the wave. At 1e-3 (this run) the zone's noise is 0.17
// of the amplitude, and the reflection after five periods, 2.7e-2, is five times the 5.2e-3 of one
// period: each pass reflects in phase with the last in the periodic box, so the reflections add.
// With the h ramp's depth bisected to w/4096 only (until scale_invariance found it) the one-period
// figure depended on the amplitude (9.1e-3, 3.67e-3, 5.2e-3 at 1e-5, 1e-4, 1e-3): the depth's steps
// were wider than the smaller waves' displacement. With the depth to round-off it is 5.27e-3 at 1e-4.
RunSpec apr_run_amp1e3(long dim, long nx, double periods) {
  RunSpec r = apr_run(dim, nx, 1, "refine", periods);
  r.label += "_amp1e-3";
  r.variant += "_amp1e-3";
  r.overrides.push_back("amplitude=1e-3");
  return r;
}

std::vector<RunSpec> runs(Tier t) {
  switch (t) {
    case Tier::smoke:
      return {run(1, 16), run(1, 32), run(1, 64), run(1, 128), run(3, 32), apr_run(1, 64, 1, "refine")};
    case Tier::standard:
      return {run(1, 16),   run(1, 32), run(1, 64), run(1, 128), run(1, 256), run(1, 64, 5.0), run(3, 32), run(3, 64),
              apr_run(1, 64, 1, "refine"), apr_run(1, 64, 1, "refine", 5.0), apr_run(1, 32, 3, "refine", 5.0),
              apr_run(1, 128, 1, "derefine", 5.0), apr_run(2, 32, 1, "refine"), apr_run(3, 16, 1, "refine")};
    case Tier::full:
      return {run(1, 16),  run(1, 32),  run(1, 64),  run(1, 128), run(1, 256), run(1, 64, 5.0),
              run(1, 128, 5.0), run(2, 64), run(3, 32), run(3, 64), run(3, 128),
              apr_run(1, 64, 1, "refine"), apr_run(1, 64, 1, "refine", 5.0), apr_run(1, 128, 1, "refine", 5.0),
              apr_run(1, 32, 3, "refine", 5.0), apr_run(1, 128, 1, "derefine", 5.0), apr_run(2, 64, 1, "refine", 5.0),
              apr_run(3, 32, 1, "refine"), apr_run(3, 32, 1, "derefine"), apr_run_amp1e3(1, 64, 5.0)};
  }
  return {};
}

}  // namespace

APRSPH_PROBLEM(sound_wave) {
  Problem p;
  p.name = "sound_wave";
  p.summary = "linear travelling sound wave against the analytic wave and the SPH dispersion relation";
  p.declare = declare;
  // nx x n_transverse^(dim-1) lattice particles; with APR the zone refined (apr_count_bound), and
  // the twin at rest beside the run doubles them.
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    const double nx = static_cast<double>(ps.integer("nx")), nt = static_cast<double>(ps.integer("n_transverse"));
    const double n = nx * std::pow(nt, dim - 1);
    const std::vector<double> lengths = [&] {
      std::vector<double> l(dim, nt / nx);
      l[0] = 1.0;
      return l;
    }();
    const double volume = std::pow(nt / nx, dim - 1);
    return apr_on(ps) ? 2.0 * apr_count_bound(ps, n, n / volume, lengths) : n;
  };
  p.measure_times = measure_times;
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
  p.runs = runs;
  p.convergence = {{"order_rho_l1_1d", "rho_l1_over_amp", "uniform_1d"}};
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  p.checks = {
      {"rho_l1_1d_n64", "rho_l1_over_amp", "d1_n64", CheckKind::below, 0.02, 0.0, st,
       "issue target 2% at 64 particles per wavelength after one period (Athena++ gates 3.7% on its grid test, "
       "GANDALF 10%); measured 0.85%",
       {"kernel_norm", "break_symmetry", "no_viscosity_switch"}},
      {"order_1d", "order_rho_l1_1d", "", CheckKind::order_at_least, 1.8, 0.0, st,
       "second-order scheme: the error is dominated by the lattice dispersion, which falls as (h k)^2; "
       "measured 1.93 +- 0.03 over 16-128 particles per wavelength",
       {"kernel_norm", "break_symmetry", "no_viscosity_switch"}},
      {"phase_vs_dispersion_1d_n64", "phase_error_discrete", "d1_n64", CheckKind::below, 5e-4, 0.0, st,
       "phase speed against the semi-discrete grad-h SPH dispersion relation (reference/sph_dispersion): what is "
       "left is time-stepping and nonlinear error, measured 1.6e-4; a dropped grad-h term gives 1.3e-3",
       {"drop_grad_h", "kernel_norm", "break_symmetry"}},
      {"amplitude_loss_1d_n64", "amplitude_loss", "d1_n64", CheckKind::below, 0.01, 0.0, st,
       "with the Cullen & Dehnen switch a linear wave is barely damped: amplitude lost after one period, "
       "1 - A/A0, measured 2.6e-3; bound 0.01 (amplitude above 0.99); constant alpha = 1 loses 8.6e-2, an "
       "asymmetric force 2.8e-2",
       {"no_viscosity_switch", "break_symmetry"}},
      {"momentum_1d_n64", "momentum_drift_max", "d1_n64", CheckKind::conservation_bound, 1e-14, 0.0, st,
       "antisymmetric pair forces conserve momentum to round-off: largest over the run 1.7e-17 of sum m(|v|+c); the bound "
       "allows 1000x accumulation; an asymmetric force gives 1.8e-12",
       {"break_symmetry"}},
      {"rho_l1_3d_n32", "rho_l1_over_amp", "d3_n32", CheckKind::below, 0.015, 0.0, st,
       "3D cubic lattice, 32 per wavelength: measured 0.72%; bound 2x measured (the 3D lattice error is larger "
       "than 1D at equal spacing)",
       {"kernel_norm", "break_symmetry", "no_viscosity_switch"}},
      {"phase_vs_dispersion_3d_n32", "phase_error_discrete", "d3_n32", CheckKind::below, 2e-3, 0.0, st,
       "3D phase speed against the 3D lattice dispersion relation: measured 6.5e-4, bound 3x",
       {"kernel_norm", "break_symmetry"}},
      // APR: the wave through one refined level, x in [0.25, 0.75], one period (two crossings).
      {"reflection_uniform_1d_n64", "reflection", "d1_n64", CheckKind::below, 1e-3, 0.0, st,
       "validates the metric: a uniform lattice has no interface to reflect at, so L (with the lattice's own "
       "phase speed in the invariants) is damping and nonlinear residue: measured 2.5e-4 (3.0e-4 after five "
       "periods; 1.2e-3 with the continuum c); bound 4x; a 5% kernel-gradient error gives 6.1e-3",
       {"kernel_norm", "break_symmetry"}},
      {"reflection_apr_1d_l1", "reflection", "d1_n64_apr_l1", CheckKind::near_baseline, 0.2, 5.271e-3, st,
       "left-going fundamental after one period over the amplitude sent, APR noise subtracted (twin at "
       "rest): measured 5.27e-3 with the defaults (3.67e-3 with the h ramp's depth bisected to w/4096 only, "
       "whose steps, 3e-5 wavelengths, were wider than the wave's displacement, so h_scale ignored the wave; "
       "4.27e-4 with number-density h: the h ramp and the children's viscosity trade reflection for the 5.7x "
       "smaller blip), 21x the uniform floor 2.5e-4 and within the issue's 1%; a regression gate within 20% of "
       "5.271e-3 (deterministic run; both ways, so an improvement is reviewed too); an asymmetric split gives "
       "3.44e-3, an asymmetric force 8.6e-2, translating the pairs along the wave's own gradient too 7.23e-3",
       {"apr_asymmetric_split", "break_symmetry", "apr_relax_no_reference"}},
      {"transmission_loss_apr_1d_l1", "transmission_loss", "d1_n64_apr_l1", CheckKind::below, 0.015, 0.0, st,
       "right-going fundamental lost after two crossings, 1 - T: measured 6.7e-3 (uniform lattice 2.4e-3: the "
       "children start at alpha_max and the zone's noise raises the switch); bound 0.015 (T above 0.985); "
       "constant alpha = 1 loses 6.6e-2",
       {"no_viscosity_switch"}},
      {"blip_max_apr_1d_l1", "blip_max", "d1_n64_apr_l1", CheckKind::below, 0.015, 0.0, st,
       "peak |drho/rho - analytic| within 2h of the boundaries over every step: measured 1.16%, the static "
       "box's value (1.16%) unchanged by the 1e-4 wave; 1.76% with separation-only relaxation, 6.56% with "
       "number-density h; the issue's 1% is not met in 1D; bound 1.3x as there; an asymmetric split gives "
       "16.2% (an asymmetric force, 1.70%, is too close to the bound to claim; momentum catches it)",
       {"apr_asymmetric_split"}},
      {"rho_dev_max_apr_1d_l1", "rho_dev_max", "d1_n64_apr_l1", CheckKind::below, 0.015, 0.0, st,
       "the worst particle anywhere against the analytic wave, band or not, over every step: measured 1.16%, "
       "in the band (beyond it 0.45%), bound 1.3x; an asymmetric split raises the band to 16.2%",
       {"apr_asymmetric_split"}},
      {"momentum_apr_1d_l1", "momentum_drift_max", "d1_n64_apr_l1", CheckKind::conservation_bound, 1e-14, 0.0, st,
       "splits keep each parent's momentum and the pair forces stay antisymmetric across levels: largest over "
       "the run 2.8e-17 of sum m(|v|+c); bound 1000x accumulation as for the uniform run; an asymmetric force gives "
       "1.0e-7 (before the pairs' translation it made this run fail, negative u at t = 0.45)",
       {"break_symmetry"}},
      invariant_check("h_rho", "d1_n64", st,
                      "rho h = m h_fact and the kernel sum at h equal to rho within the h-rho iteration's stopping "
                      "bound (8 d h_tolerance = 8e-10 here), every particle every 10 steps: 0 violations; a density "
                      "sum without the particle's own W(0) is 55% off (the sum with it over the solver's)",
                      {"density_no_self"}),
  };
  return p;
}
