// The generic run loop shared by `aprsph run` and `aprsph verify`.
#include "verification/runner/run_loop.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "solver/core/error.hpp"
#include "solver/driver/conserved.hpp"
#include "verification/runner/common_params.hpp"
#include "verification/runner/invariants.hpp"
#include "verification/runner/progress.hpp"
#include "verification/setup/apr_params.hpp"

#ifndef APRSPH_COMMIT
#define APRSPH_COMMIT "unknown"
#endif
#ifndef APRSPH_CXX_FLAGS
#define APRSPH_CXX_FLAGS ""
#endif

namespace aprsph::verification {

namespace fs = std::filesystem;
using nlohmann::json;

std::string build_commit() { return APRSPH_COMMIT; }
std::string build_compiler() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return "GNU " + std::to_string(__GNUC__) + "." + std::to_string(__GNUC_MINOR__) + "." +
         std::to_string(__GNUC_PATCHLEVEL__);
#else
  return "unknown";
#endif
}
std::string build_flags() { return APRSPH_CXX_FLAGS; }

ParamSet problem_params(const Problem& problem) {
  ParamSet p;
  declare_common_params(p);
  if (problem.declare) problem.declare(p);
  return p;
}

namespace {

// Writes text to path via a temporary file and a rename.
void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError("cannot write " + tmp.string());
    out << text;
    if (!out) throw InputError("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

template <int D>
void check_initial_conditions(const ParticleSet<D>& p) {
  if (p.size() == 0) throw InputError("initial conditions have no particles");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool finite = p.pos[i].allFinite() && p.vel[i].allFinite() && std::isfinite(p.mass[i]) &&
                        std::isfinite(p.h[i]) && std::isfinite(p.u[i]);
    if (!finite) throw InputError("initial conditions: non-finite value for particle id " + std::to_string(p.id[i]));
    if (!(p.mass[i] > 0.0) || !(p.h[i] > 0.0) || p.u[i] < 0.0)
      throw InputError("initial conditions: non-positive mass or h, or negative u, for particle id " +
                       std::to_string(p.id[i]));
  }
}

// Stability gates after each step: NaN/Inf, non-positive density, negative energy.
template <int D>
void check_state(const Simulation<D>& sim) {
  const auto& p = sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.pos[i].allFinite() || !p.vel[i].allFinite() || !std::isfinite(p.u[i]) || !std::isfinite(p.rho[i]))
      throw StabilityError("non-finite state for particle id " + std::to_string(p.id[i]) + " at t = " +
                           std::to_string(sim.time));
    if (!(p.rho[i] > 0.0)) throw StabilityError("non-positive density at particle id " + std::to_string(p.id[i]));
    if (sim.hydro.eos.evolves_u() && p.u[i] < 0.0)
      throw StabilityError("negative internal energy at particle id " + std::to_string(p.id[i]) + " at t = " +
                           std::to_string(sim.time));
  }
  const auto& pm = sim.point_masses;
  for (std::size_t k = 0; k < pm.size(); ++k)
    if (!pm.pos[k].allFinite() || !pm.vel[k].allFinite() || !std::isfinite(pm.mass[k]))
      throw StabilityError("non-finite state for point mass id " + std::to_string(pm.id[k]) + " at t = " +
                           std::to_string(sim.time));
}

template <int D>
Conserved totals(const Simulation<D>& sim) {
  return conserved_totals(sim.particles, sim.point_masses, sim.gravity);
}

// A row of conservation.csv: gas and point masses together (epot is their gravitational energy,
// 0 without point masses; etot = ekin + etherm + epot; esink the energy the modules took out, e.g.
// by accretion, so etot + esink is what the integration conserves).
template <int D>
double energy_sink(const Simulation<D>& sim) {
  double sink = 0.0;
  for (const auto& m : sim.modules()) sink += m->energy_removed();
  return sink;
}

template <int D>
std::string conservation_row(const Simulation<D>& sim, const Conserved& c) {
  const double sink = energy_sink(sim);
  std::ostringstream os;
  os << std::setprecision(17) << sim.time << ',' << sim.particles.size() << ',' << c.mass;
  for (double v : c.momentum) os << ',' << v;
  for (double v : c.angular_momentum) os << ',' << v;
  os << ',' << c.kinetic << ',' << c.thermal << ',' << c.total_energy() << ',' << c.potential << ',' << sink << '\n';
  return os.str();
}

// The solver's settings from the parameters, and the test-only defects (the box's wrap too).
template <int D>
void configure_solver(Simulation<D>& sim, const ParamSet& params, const RunOptions& opt) {
  sim.hydro = hydro_config_from(params);
  sim.defects = opt.defects;
  sim.box.defect_wrap_x_length = opt.defects.wrap_x_length;
  sim.dt_max = params.real("dt_max");
  sim.integrator = integrator_config_from(params);
  sim.gravity = gravity_config_from(params);
}

template <int D>
void run_dim(const Problem& problem, const ParamSet& params, const RunOptions& opt, json& result,
             std::ostream& log) {
  const SceneFns<D>& fns = scene_fns<D>(problem);
  const fs::path dir(opt.out_dir);
  Simulation<D> sim;
  configure_solver(sim, params, opt);
  const bool restart = !opt.restart_from.empty();
  if (restart) {
    const SnapshotMeta stored = read_snapshot(opt.restart_from, sim);
    fns.setup(params, sim, false);
    for (auto& m : sim.modules()) m->load_state(stored.module_state);
    sim.prepare_restart();
  } else {
    fns.setup(params, sim, true);
    check_initial_conditions(sim.particles);
    sim.initialise();
  }
  const double t_end = params.real("t_end");
  std::vector<double> measure_times = problem.measure_times ? problem.measure_times(params) : std::vector<double>{t_end};
  const long n_snap = params.integer("n_snapshots");
  const long max_steps = params.integer("max_steps");
  const long cons_every = params.integer("conservation_every");
  const double t0 = sim.time;
  std::vector<double> snap_times;
  // Absolute times from t = 0, so a restarted run stops at the same times as the original.
  for (long k = 1; k <= n_snap; ++k) snap_times.push_back(t_end * k / (n_snap + 1));
  snap_times.push_back(t_end);

  SnapshotMeta meta;
  meta.problem = problem.name;
  meta.commit = build_commit();
  meta.parameters = params.resolved_text();
  json snapshots = json::array();
  int snap_index = 0;
  auto write_snap = [&](const Measurement* m) {
    char name[32];
    std::snprintf(name, sizeof name, "snap_%04d.h5", snap_index++);
    meta.datasets = m ? m->datasets : std::map<std::string, std::vector<double>>{};
    meta.module_state.clear();
    for (const auto& mod : sim.modules()) mod->save_state(meta.module_state);
    write_snapshot((dir / name).string(), sim, meta);
    snapshots.push_back(name);
  };
  std::string cons_text = "time,n,mass,px,py,pz,lx,ly,lz,ekin,etherm,etot,epot,esink\n";
  InvariantMonitor<D> invariants(sim, invariant_settings_from(params));
  invariants.after_step(sim, 0, false);
  const Conserved c0 = totals(sim);
  const double sink0 = energy_sink(sim);
  cons_text += conservation_row(sim, c0);
  if (!restart) write_snap(nullptr);

  const std::size_t n0 = sim.particles.size();
  const double growth = params.real("max_particle_growth");
  const double collapse = params.real("dt_collapse_fraction");
  const double dt_first = sim.dt_next;
  Progress progress(opt.progress, problem.name + "/" + opt.label, t0, t_end);
  Metrics metrics;
  json rechecks = json::array();
  std::size_t next_measure = 0, next_snap = 0;
  while (next_measure < measure_times.size() && measure_times[next_measure] < t0) ++next_measure;
  while (next_snap < snap_times.size() && snap_times[next_snap] <= t0) ++next_snap;
  const auto wall0 = std::chrono::steady_clock::now();
  const long updates0 = sim.particle_updates;
  const long steps0 = sim.step_count;
  Measurement last;
  bool measured_any = false;
  auto do_measure = [&](int k) {
    last = fns.measure(params, sim, k);
    measured_any = true;
    for (const auto& [name, v] : last.metrics) metrics[name] = v;
    rechecks = json::array();
    for (const auto& r : last.rechecks)
      rechecks.push_back({{"metric", r.metric}, {"kind", r.kind}, {"field", r.field}, {"reference", r.reference},
                          {"divide_by", r.divide_by}, {"exclude_fixed", r.exclude_fixed}});
  };
  if (next_measure < measure_times.size() && measure_times[next_measure] <= sim.time)
    do_measure(static_cast<int>(next_measure++));
  while (sim.time < t_end) {
    double stop = t_end;
    if (next_measure < measure_times.size()) stop = std::min(stop, measure_times[next_measure]);
    if (next_snap < snap_times.size()) stop = std::min(stop, snap_times[next_snap]);
    const double remaining = stop - sim.time;
    // Avoid a sliver step just before a stop: stretch to it when within 1e-12 relative.
    sim.step(remaining);
    if (std::abs(stop - sim.time) <= 1e-12 * std::max(1.0, std::abs(stop))) sim.time = stop;
    check_state(sim);
    if (sim.dt_next < collapse * dt_first)
      throw StabilityError("timestep collapse: dt = " + std::to_string(sim.dt_next) + " < " +
                           std::to_string(collapse) + " x initial dt at t = " + std::to_string(sim.time));
    if (static_cast<double>(sim.particles.size()) > growth * static_cast<double>(n0))
      throw StabilityError("particle count grew from " + std::to_string(n0) + " to " +
                           std::to_string(sim.particles.size()));
    invariants.after_step(sim, sim.step_count - steps0, sim.time >= t_end);
    if ((sim.step_count - steps0) % cons_every == 0 || sim.time >= t_end)
      cons_text += conservation_row(sim, totals(sim));
    while (next_measure < measure_times.size() && measure_times[next_measure] <= sim.time)
      do_measure(static_cast<int>(next_measure++));
    bool snap_now = false;
    while (next_snap < snap_times.size() && snap_times[next_snap] <= sim.time) {
      ++next_snap;
      snap_now = true;
    }
    if (snap_now) write_snap(sim.time >= t_end && measured_any ? &last : nullptr);
    progress.update(sim.time, sim.step_count);
    if (max_steps > 0 && sim.step_count - steps0 >= max_steps) {
      // Stopped early by max_steps: the final state is still written.
      if (!snap_now) write_snap(nullptr);
      break;
    }
  }
  invariants.after_step(sim, sim.step_count - steps0, true);
  progress.finish(sim.time, sim.step_count);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!measured_any) do_measure(static_cast<int>(measure_times.size()) - 1);
  const Conserved c1 = totals(sim);
  // Momentum errors relative to sum m (|v| + c_s) at the start: meaningful for gas at rest too.
  double p_scale = c0.momentum_scale;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    p_scale += sim.particles.mass[i] * particle_sound_speed(sim.hydro.eos, sim.particles, i, sim.particles.u[i]);
  double dp = 0.0;
  for (int k = 0; k < 3; ++k) dp += (c1.momentum[k] - c0.momentum[k]) * (c1.momentum[k] - c0.momentum[k]);
  metrics["mass_drift"] = std::abs(c1.mass - c0.mass) / c0.mass;
  metrics["momentum_drift"] = std::sqrt(dp) / p_scale;
  // With the modules' sink terms (accretion) added back: what the integration itself conserves.
  metrics["energy_drift"] =
      std::abs(c1.total_energy() + energy_sink(sim) - c0.total_energy() - sink0) / std::abs(c0.total_energy());
  metrics["wall_seconds"] = wall;
  metrics["steps"] = static_cast<double>(sim.step_count - steps0);
  metrics["particle_updates"] = static_cast<double>(sim.particle_updates - updates0);
  metrics["updates_per_second"] = wall > 0 ? (sim.particle_updates - updates0) / wall : 0.0;
  metrics["n_particles"] = static_cast<double>(sim.particles.size());
  invariants.add_metrics(metrics);
  json zones = json::array();
  if (fns.zones)
    for (const auto& z : fns.zones(params, sim)) zones.push_back({{"centre", z.centre}, {"radii", z.radii}});
  write_atomically(dir / "conservation.csv", cons_text);
  // The modules' time series: APR's ledger of every update (apr_ledger.csv), accretion.csv.
  for (const auto& m : sim.modules()) m->write_series(dir.string());
  result["n_particles"] = sim.particles.size();
  result["metrics"] = metrics;
  result["snapshots"] = snapshots;
  result["conservation"] = "conservation.csv";
  result["zones"] = zones;
  result["recheck"] = rechecks;
  result["apr_ledger"] = fs::exists(dir / "apr_ledger.csv") ? json("apr_ledger.csv") : json(nullptr);
  result["accretion"] = fs::exists(dir / "accretion.csv") ? json("accretion.csv") : json(nullptr);
  result["invariants"] = invariants.to_json();
  log << "finished at t = " << sim.time << " after " << sim.step_count << " steps, " << wall << " s\n";
  for (const auto& [stage, s] : sim.timers.seconds) log << "  stage " << stage << ": " << s << " s\n";
  for (const auto& [what, c] : sim.timers.counts) log << "  count " << what << ": " << c << "\n";
}

}  // namespace

json execute_run(const Problem& problem, ParamSet params, const RunOptions& opt) {
  resolve_apr_defaults(params);
  params.validate();
  if (params.real("alpha_min") > params.real("alpha_max"))
    throw InputError("parameter 'alpha_min' must not exceed 'alpha_max'");
  const int dim = static_cast<int>(params.integer("dim"));
  if (std::find(problem.dims.begin(), problem.dims.end(), dim) == problem.dims.end())
    throw InputError("parameter 'dim' = " + std::to_string(dim) + " is not supported by problem " + problem.name);
  const fs::path dir(opt.out_dir);
  fs::create_directories(dir);
  write_atomically(dir / "params.toml", params.to_toml());
  std::ofstream log(dir / "log.txt");
  log << "aprsph " << build_commit() << " problem " << problem.name << " label " << opt.label << " threads "
      << omp_get_max_threads() << "\n";
  json result = {{"schema", "aprsph-result/1"},   {"problem", problem.name}, {"label", opt.label},
                 {"variant", opt.variant},        {"resolution", opt.resolution}, {"dim", dim},
                 {"parameters", params.resolved_text()}, {"status", "ok"}, {"error", nullptr}};
  try {
    if (dim == 1) run_dim<1>(problem, params, opt, result, log);
    else if (dim == 2) run_dim<2>(problem, params, opt, result, log);
    else run_dim<3>(problem, params, opt, result, log);
  } catch (const StabilityError& e) {
    result["status"] = "failed";
    result["error"] = e.what();
    if (!result.contains("metrics")) result["metrics"] = json::object();
    if (!result.contains("snapshots")) result["snapshots"] = json::array();
    log << "FAILED: " << e.what() << "\n";
  }
  write_atomically(dir / "result.json", result.dump(1) + "\n");
  return result;
}

}  // namespace aprsph::verification
