// The generic run loop shared by `aprsph run` and `aprsph verify`.
#include "verification/runner/run_loop.hpp"

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>

#include "solver/core/error.hpp"
#include "solver/driver/conserved.hpp"
#include "solver/io/time_series.hpp"
#include "solver/kernels/kernels.hpp"
#include "solver/particles/field_checks.hpp"
#include "verification/runner/common_params.hpp"
#include "verification/runner/interrupt.hpp"
#include "verification/runner/invariants.hpp"
#include "verification/runner/progress.hpp"
#include "verification/runner/run_record.hpp"
#include "verification/runner/run_state.hpp"
#include "verification/runner/size_check.hpp"
#include "verification/runner/stability_gates.hpp"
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

std::string build_id() {
  // FNV-1a (64 bit) of the running executable's bytes: any rebuild that changes the code changes it,
  // where the commit (read when CMake configures) stays the same across edits and rebuilds.
  static const std::string id = [] {
    std::ifstream exe("/proc/self/exe", std::ios::binary);
    if (!exe) return std::string("unknown");
    std::uint64_t h = 1469598103934665603ull;
    char buf[1 << 16];
    while (exe.read(buf, sizeof buf) || exe.gcount() > 0) {
      for (std::streamsize i = 0; i < exe.gcount(); ++i) {
        h ^= static_cast<unsigned char>(buf[i]);
        h *= 1099511628211ull;
      }
      if (!exe) break;
    }
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return std::string(text);
  }();
  return id;
}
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

std::string snapshot_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "snap_%04d.h5", index);
  return name;
}

namespace {

constexpr const char* kConservation = "conservation.csv";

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

// A fresh run replaces whatever run its directory held: earlier snapshots (which a later
// --resume would otherwise take for this run's) and temporary files go.
void clear_run_files(const fs::path& dir, bool snapshots) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const bool snap = name == kInterruptedSnapshot || (name.rfind("snap_", 0) == 0 && e.path().extension() == ".h5");
    if (e.path().extension() == ".tmp" || (snapshots && snap)) fs::remove(e.path());
  }
}

// Over several processes (sim.domain) every function below that sums or counts over the gas takes
// every process's share, and is called by every process together.
template <int D>
Conserved totals(const Simulation<D>& sim) {
  if (!sim.domain) return conserved_totals(sim.particles, sim.point_masses, sim.gravity);
  return conserved_totals_shared(sim.particles, sim.point_masses, sim.gravity,
                                 [&](const std::vector<double>& x) { return sim.domain->gather_everywhere(x); });
}

template <int D>
double sum_over_processes(const Simulation<D>& sim, double x) {
  if (!sim.domain) return x;
  std::vector<double> v{x};
  sim.domain->sum_over_processes(v);
  return v[0];
}
template <int D>
double min_over_processes(const Simulation<D>& sim, double x) {
  return sim.domain ? sim.domain->min_over_processes(x) : x;
}
template <int D>
double gas_count(const Simulation<D>& sim) {
  return sum_over_processes(sim, static_cast<double>(sim.particles.size()));
}
template <int D>
bool on_root(const Simulation<D>& sim) {
  return !sim.domain || sim.domain->rank() == 0;
}

// Every particle of a run over several processes gathered on rank 0 into `v`, beside what every
// process holds (settings, point masses, time): what measurements, snapshots and the observing
// modules (which `v` holds) read. Called by every process together; `v` is left alone elsewhere.
template <int D>
void gather_whole(const Simulation<D>& sim, Simulation<D>& v) {
  ParticleSet<D> all = sim.domain->gather(sim.particles);
  const double updates = sum_over_processes(sim, static_cast<double>(sim.particle_updates));
  if (sim.domain->rank() != 0) return;
  v.particles = std::move(all);
  v.point_masses = sim.point_masses;
  v.gravity = sim.gravity;
  v.box = sim.box;
  v.hydro = sim.hydro;
  v.defects = sim.defects;
  v.time = sim.time;
  v.step_count = sim.step_count;
  v.dt_next = sim.dt_next;
  v.dt_max = sim.dt_max;
  v.particle_updates = static_cast<long>(updates);
  v.integrator = sim.integrator;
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

const char* kConservationHeader = "time,n,mass,px,py,pz,lx,ly,lz,ekin,etherm,etot,epot,esink";

template <int D>
std::string conservation_row(const Simulation<D>& sim, const Conserved& c, double n_gas) {
  const double sink = energy_sink(sim);
  std::ostringstream os;
  os << std::setprecision(17) << sim.time << ',' << static_cast<long>(n_gas) << ',' << c.mass;
  for (double v : c.momentum) os << ',' << v;
  for (double v : c.angular_momentum) os << ',' << v;
  os << ',' << c.kinetic << ',' << c.thermal << ',' << c.total_energy() << ',' << c.potential << ',' << sink;
  return os.str();
}

// The rows the modules made since the last call, dropped (the processes that write no files).
template <int D>
void discard_module_rows(const Simulation<D>& sim) {
  std::map<std::string, std::vector<std::string>> rows;
  for (const auto& m : sim.modules()) m->take_series_rows(rows);
}

// The stability gates after a step (stability_gates.hpp). Over several processes every process
// learns whether any failed and all stop together; one that failed alone names it on its stderr.
template <int D>
void check_gates(const Simulation<D>& sim, const RunOrigin& origin, const ParamSet& params) {
  const double n_gas = gas_count(sim);
  std::string failure;
  try {
    check_state(sim);
    check_run(sim, origin, params, n_gas);
  } catch (const StabilityError& e) {
    failure = e.what();
  }
  if (!sim.domain) {
    if (!failure.empty()) throw StabilityError(failure);
    return;
  }
  if (!failure.empty() && sim.domain->rank() != 0)
    std::fprintf(stderr, "process %d: %s\n", sim.domain->rank(), failure.c_str());
  if (min_over_processes(sim, failure.empty() ? 1.0 : 0.0) > 0.0) return;
  throw StabilityError(failure.empty() ? "a stability gate failed on another process (named on its stderr)" : failure);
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

// Builds the scene (fresh) or reads it from the snapshot, with the modules' state (restart and
// resume); returns the snapshot's metadata (empty for a fresh run).
// Over several processes the modules that only observe are handed to `observers` (the run loop
// runs them on rank 0 on the gathered particles), distributed ones (accretion) stay; any other
// is refused.
template <int D>
SnapshotMeta start_simulation(const SceneFns<D>& fns, const ParamSet& params, const RunOptions& opt,
                              Simulation<D>& sim, std::vector<std::unique_ptr<StepModule<D>>>* observers = nullptr) {
  configure_solver(sim, params, opt);
  // Over several processes, each keeps its share of what all of them set up or read.
  const auto share = [&] {
    if (!opt.decomposition.active()) return;
    // Distributed modules (accretion) stay, and act on every process's share; probes beside them
    // would not see what they record on the other processes, so they are refused together.
    bool distributed = false;
    std::vector<std::unique_ptr<StepModule<D>>> kept;
    for (auto& m : sim.take_modules()) {
      if (!m->observer() && !m->distributed())
        throw InputError(std::string("a run over several processes does not yet support the step module '") +
                         m->name() + "' (APR and twin runs are not distributed yet)");
      distributed = distributed || m->distributed();
      if (m->distributed()) kept.push_back(std::move(m));
      else if (observers) observers->push_back(std::move(m));
    }
    if (distributed && observers && !observers->empty())
      throw InputError(std::string("a run over several processes does not yet support the probe '") +
                       observers->front()->name() + "' beside accretion (it would see one process's accretion only)");
    for (auto& m : kept) sim.add_module(std::move(m));
    sim.domain = opt.decomposition.make<D>();
    sim.domain->take_share(sim.particles, sim.box);
    if (sim.domain->rank() != 0) sim.particle_updates = 0;  // so their sum is the run's count
  };
  if (opt.restart_from.empty()) {
    fns.setup(params, sim, true);
    for (const std::string& bad : {first_invalid_field(sim.particles, "initial conditions: gas", false),
                                   first_invalid_field(sim.point_masses, "initial conditions: point masses", false)})
      if (!bad.empty()) throw InputError(bad);
    share();
    sim.initialise();
    return {};
  }
  SnapshotMeta meta = read_snapshot(opt.restart_from, sim);
  fns.setup(params, sim, false);
  if (const char* m = unrestartable_module(sim); m && opt.resume)
    throw InputError("this run keeps the step module '" + std::string(m) +
                     "', whose state snapshots do not hold: it cannot be resumed bit-identically");
  for (auto& m : sim.modules()) m->load_state(meta.module_state);
  share();
  sim.prepare_restart();
  return meta;
}

// Snapshot times from t = 0, so a restarted run stops at the same times as the original.
std::vector<double> snapshot_times(const ParamSet& params) {
  const double t_end = params.real("t_end");
  const long n_snap = params.integer("n_snapshots");
  std::vector<double> t;
  for (long k = 1; k <= n_snap; ++k) t.push_back(t_end * k / (n_snap + 1));
  t.push_back(t_end);
  return t;
}

// User plus system CPU time of the whole process, all threads (getrusage).
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

// Drift of the conserved totals c1 from the start: mass and energy relative to their start values,
// momentum relative to sum m (|v| + c_s) (the start's m |v| plus the present m c_s: meaningful for gas
// at rest too); energy with the modules' sink terms (accretion) added back, what the integration conserves.
struct Drifts {
  double mass, momentum, energy;
};

template <int D>
Drifts drifts(const Simulation<D>& sim, const RunOrigin& origin, const Conserved& c1) {
  const Conserved& c0 = origin.c0;
  double p_scale = sim.domain ? 0.0 : c0.momentum_scale;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    p_scale += sim.particles.mass[i] * particle_sound_speed(sim.hydro.eos, sim.particles, i, sim.particles.u[i]);
  if (sim.domain) p_scale = c0.momentum_scale + sum_over_processes(sim, p_scale);
  double dp = 0.0;
  for (int k = 0; k < 3; ++k) dp += (c1.momentum[k] - c0.momentum[k]) * (c1.momentum[k] - c0.momentum[k]);
  return {std::abs(c1.mass - c0.mass) / c0.mass, std::sqrt(dp) / p_scale,
          std::abs(c1.total_energy() + energy_sink(sim) - c0.total_energy() - origin.sink0) / std::abs(c0.total_energy())};
}

// The largest drifts at any row of conservation.csv so far (every step by default), kept among the
// metrics so a resumed run carries them on: a gate on them sees the whole run, not only its end.
constexpr const char* kDriftMax[] = {"mass_drift_max", "momentum_drift_max", "energy_drift_max"};

template <int D>
void track_drift_max(const Simulation<D>& sim, const RunOrigin& origin, const Conserved& c1, Metrics& metrics) {
  const Drifts d = drifts(sim, origin, c1);
  const double now[] = {d.mass, d.momentum, d.energy};
  for (int k = 0; k < 3; ++k) {
    const auto it = metrics.find(kDriftMax[k]);
    metrics[kDriftMax[k]] = it == metrics.end() ? now[k] : std::max(it->second, now[k]);
  }
  // The stability margins: the smallest density and internal energy of any mobile particle at any
  // row so far, over the smallest at the start (rho_min_ratio, u_min_ratio; 1 for gas that never
  // thins or cools below its start, near 0 where it approaches vacuum or zero temperature).
  const auto& p = sim.particles;
  double rho_min = INFINITY, u_min = INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) rho_min = std::min(rho_min, p.rho[i]), u_min = std::min(u_min, p.u[i]);
  rho_min = min_over_processes(sim, rho_min);
  u_min = min_over_processes(sim, u_min);
  if (!std::isfinite(rho_min)) return;
  for (const auto& [name, v] : {std::pair{"rho", rho_min}, std::pair{"u", u_min}}) {
    const std::string start = std::string(name) + "_min_start", ratio = std::string(name) + "_min_ratio";
    if (!metrics.count(start)) metrics[start] = v;
    const double r = metrics[start] > 0.0 ? v / metrics[start] : 1.0;
    metrics[ratio] = metrics.count(ratio) ? std::min(metrics[ratio], r) : r;
  }
}

// The metrics every run reports, from the totals at the start and at the end.
template <int D>
void add_run_metrics(const Simulation<D>& sim, const RunOrigin& origin, double wall, Metrics& metrics) {
  const Conserved c1 = totals(sim);
  const Drifts d = drifts(sim, origin, c1);
  const double updates = sum_over_processes(sim, static_cast<double>(sim.particle_updates)) -
                         static_cast<double>(origin.updates0);
  metrics["mass_drift"] = d.mass;
  metrics["momentum_drift"] = d.momentum;
  metrics["energy_drift"] = d.energy;
  track_drift_max(sim, origin, c1, metrics);  // the end too, when conservation_every skips it
  metrics["wall_seconds"] = wall;
  metrics["steps"] = static_cast<double>(sim.step_count - origin.steps0);
  metrics["particle_updates"] = updates;
  metrics["updates_per_second"] = wall > 0 ? updates / wall : 0.0;
  metrics["n_particles"] = gas_count(sim);
}

template <int D>
void run_dim(const Problem& problem, const ParamSet& params, const RunOptions& opt, json& result,
             std::ostream& log) {
  const SceneFns<D>& fns = scene_fns<D>(problem);
  const fs::path dir(opt.out_dir);
  Simulation<D> sim;
  RunRecord<D> rec;
  // Over several processes, `whole` holds every particle gathered on rank 0 when something needs
  // them all, and the observing modules (probes), which it runs before each step.
  Simulation<D> whole;
  std::vector<std::unique_ptr<StepModule<D>>> observers;
  const SnapshotMeta start = start_simulation(fns, params, opt, sim, &observers);
  const bool observing = !observers.empty();  // the same on every process: each set up the same scene
  for (auto& m : observers) whole.add_module(std::move(m));
  // What the series, snapshots and measurements read: the run, or `whole` (rank 0); and which of
  // the two holds the modules (their series and state): over several processes `whole` holds the
  // probes, the run the distributed modules (never both).
  const Simulation<D>& seen = sim.domain ? whole : sim;
  const Simulation<D>& with_modules = sim.domain && sim.modules().empty() ? whole : sim;
  const bool resume = opt.resume;
  // Over several processes rank 0 alone writes files.
  const bool root = on_root(sim);
  if (root) clear_run_files(dir, opt.restart_from.empty());
  rec.origin = resume ? RunOrigin::load(start.run_state)
                      : RunOrigin{totals(sim), energy_sink(sim), sim.dt_next, gas_count(sim), sim.step_count,
                                  static_cast<long>(sum_over_processes(sim, static_cast<double>(sim.particle_updates)))};
  rec.meta.problem = problem.name;
  rec.meta.commit = build_commit();
  rec.meta.parameters = params.resolved_text();
  std::optional<TimeSeriesSet> series;
  if (root) {
    series.emplace(dir.string(), resume ? &start.run_state : nullptr);
    series->open(kConservation, kConservationHeader);
    open_module_series(with_modules, *series);
  }
  // What looks at every particle: the run itself, or every process's share gathered on rank 0
  // (null on the others). Called by every process together. The particles change only in a step,
  // so a second call at the same step and time (a snapshot beside a measurement and an
  // invariants check) reuses the gather; every process takes the same decision.
  long gathered_step = -1;
  double gathered_time = NAN;
  const auto whole_run = [&]() -> const Simulation<D>* {
    if (!sim.domain) return &sim;
    if (sim.step_count != gathered_step || !(sim.time == gathered_time)) {
      gather_whole(sim, whole);
      gathered_step = sim.step_count;
      gathered_time = sim.time;
    }
    return root ? &whole : nullptr;
  };
  // The run-time invariants; over several processes checked on rank 0 on the gathered particles,
  // with a tree built over them there (the h-rho relation and kernel sums against every particle,
  // ids unique over every process, masses), when due.
  if (sim.domain) whole_run();
  Simulation<D>& checked = sim.domain ? whole : sim;
  InvariantMonitor<D> invariants(checked, invariant_settings_from(params));
  rec.invariants = &invariants;
  const auto check_invariants = [&](long steps, bool last) {
    if (!sim.domain) return invariants.after_step(sim, steps, last);
    if (!invariants.due(steps, last)) return;
    if (!whole_run()) return invariants.passed(steps);
    whole.prepare_restart();
    invariants.after_step(whole, steps, last);
  };
  if (resume) {
    invariants.restore_state(checked, start.run_state, start.run_notes);
    rec.metrics = load_metrics(start.run_state);
    rec.next_snapshot = static_cast<int>(state_value(start.run_state, "next_snapshot"));
    rec.wall_before = state_value(start.run_state, "wall_seconds");
    if (root) {
      for (int k = 0; k < rec.next_snapshot; ++k)
        if (fs::exists(dir / snapshot_name(k))) rec.snapshots.push_back(snapshot_name(k));
      // Later snapshots (unreadable ones the resume passed over) are made again as the run gets there.
      for (int k = rec.next_snapshot; fs::exists(dir / snapshot_name(k)); ++k) fs::remove(dir / snapshot_name(k));
    }
    log << "resumed from " << opt.restart_from << " at t = " << sim.time << ", step " << sim.step_count << "\n";
  } else {
    check_invariants(0, false);
    const std::string row = conservation_row(sim, rec.origin.c0, rec.origin.n0);
    if (series) (*series)[kConservation].append(row);
    track_drift_max(sim, rec.origin, rec.origin.c0, rec.metrics);
    if (series) append_module_rows(with_modules, *series);
    else discard_module_rows(sim);
  }
  const double cpu0 = process_cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  const auto wall_now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  const auto write_to = [&](const fs::path& file, const Measurement* m) {
    if (const Simulation<D>* w = whole_run()) rec.write(*w, *series, file, m, wall_now(), &with_modules);
  };
  auto write_snap = [&](const Measurement* m) {
    const std::string name = snapshot_name(rec.next_snapshot++);
    write_to(dir / name, m);
    rec.snapshots.push_back(name);
  };
  if (opt.restart_from.empty()) write_snap(nullptr);

  const double t_end = params.real("t_end");
  const std::vector<double> measure_times =
      problem.measure_times ? problem.measure_times(params) : std::vector<double>{t_end};
  const std::vector<double> snap_times = snapshot_times(params);
  const long max_steps = params.integer("max_steps");
  const long cons_every = params.integer("conservation_every");
  const double t0 = sim.time;
  Progress progress(opt.progress && root, problem.name + "/" + opt.label, t0, t_end, rec.origin.steps0, max_steps);
  json rechecks = json::array();
  std::size_t next_measure = 0, next_snap = 0;
  while (next_measure < measure_times.size() && measure_times[next_measure] < t0) ++next_measure;
  while (next_snap < snap_times.size() && snap_times[next_snap] <= t0) ++next_snap;
  Measurement last;
  bool measured_any = false;
  auto do_measure = [&](int k) {
    measured_any = true;
    const Simulation<D>* w = whole_run();
    if (!w) return;
    last = fns.measure(params, *w, k);
    for (const auto& [name, v] : last.metrics) rec.metrics[name] = v;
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
    // The observers see the state each step starts from, as the step's own modules would.
    if (sim.domain && observing && whole_run())
      for (const auto& m : whole.modules()) m->before_step(whole);
    // Avoid a sliver step just before a stop: stretch to it when within 1e-12 relative (of the
    // stop time itself: an absolute 1e-12 ended a run whose t_end is 2e-21 after its first step).
    sim.step(remaining);
    const double snap = sim.defects.time_snap_absolute ? 1e-12 * std::max(1.0, std::abs(stop)) : 1e-12 * std::abs(stop);
    if (std::abs(stop - sim.time) <= snap) sim.time = stop;
    check_gates(sim, rec.origin, params);
    check_invariants(sim.step_count - rec.origin.steps0, sim.time >= t_end);
    if ((sim.step_count - rec.origin.steps0) % cons_every == 0 || sim.time >= t_end) {
      const Conserved c = totals(sim);
      const std::string row = conservation_row(sim, c, gas_count(sim));
      if (series) (*series)[kConservation].append(row);
      track_drift_max(sim, rec.origin, c, rec.metrics);
    }
    if (series) append_module_rows(with_modules, *series);
    else discard_module_rows(sim);
    while (next_measure < measure_times.size() && measure_times[next_measure] <= sim.time)
      do_measure(static_cast<int>(next_measure++));
    bool snap_now = false;
    while (next_snap < snap_times.size() && snap_times[next_snap] <= sim.time) {
      ++next_snap;
      snap_now = true;
    }
    if (snap_now) write_snap(sim.time >= t_end && measured_any ? &last : nullptr);
    progress.update(sim.time, sim.step_count);
    if (max_steps > 0 && sim.step_count - rec.origin.steps0 >= max_steps) {
      // Stopped early by max_steps: the final state is still written.
      if (!snap_now) write_snap(nullptr);
      break;
    }
    // Every process stops at the same step, when a signal reached any of them.
    if (const int sig = static_cast<int>(-min_over_processes(sim, -static_cast<double>(pending_interrupt())))) {
      write_to(dir / kInterruptedSnapshot, nullptr);
      throw Interrupted(sig, sim.time, sim.step_count, (dir / kInterruptedSnapshot).string());
    }
  }
  check_invariants(sim.step_count - rec.origin.steps0, true);
  progress.finish(sim.time, sim.step_count);
  const double wall = rec.wall_before + wall_now();
  if (!measured_any) do_measure(static_cast<int>(measure_times.size()) - 1);
  add_run_metrics(sim, rec.origin, wall, rec.metrics);
  // CPU seconds of every thread: a cost that a loaded machine stretches far less than the wall
  // time; only for a run that had the process to itself and was not resumed (earlier attempts'
  // CPU time is not kept).
  const double cpu = sum_over_processes(sim, process_cpu_seconds() - cpu0);
  if (opt.sole_run && !resume) rec.metrics["cpu_seconds"] = cpu;
  invariants.add_metrics(rec.metrics);
  json zones = json::array();
  if (fns.zones && root)
    for (const auto& z : fns.zones(params, seen)) zones.push_back({{"centre", z.centre}, {"radii", z.radii}});
  // An interruption this run has now made up for leaves no snapshot behind.
  if (root) fs::remove(dir / kInterruptedSnapshot);
  result["n_particles"] = static_cast<std::size_t>(rec.metrics["n_particles"]);
  result["metrics"] = rec.metrics;
  result["snapshots"] = rec.snapshots;
  result["conservation"] = kConservation;
  result["zones"] = zones;
  result["recheck"] = rechecks;
  for (const char* name : {"apr_ledger", "accretion"})
    result[name] = series && series->has(std::string(name) + ".csv") ? json(std::string(name) + ".csv") : json(nullptr);
  result["invariants"] = invariants.to_json();
  if (sim.domain) result["processes"] = sim.domain->size();
  log << "finished at t = " << sim.time << " after " << sim.step_count << " steps, " << wall << " s\n";
  for (const auto& [stage, s] : sim.timers.seconds) log << "  stage " << stage << ": " << s << " s\n";
  for (const auto& [what, c] : sim.timers.counts) log << "  count " << what << ": " << c << "\n";
}

}  // namespace

void resolve_run_defaults(const Problem& problem, ParamSet& params) {
  params.validate();  // dim first, so the dimension defaults see a valid one
  if (problem.dimension_defaults) problem.dimension_defaults(params, static_cast<int>(params.integer("dim")));
  resolve_apr_defaults(params);
  params.validate();
}

namespace {

// The checks every run passes before anything is written: parameters, dimension, size.
SizeEstimate checked_size(const Problem& problem, ParamSet& params, const RunOptions& opt) {
  resolve_run_defaults(problem, params);
  if (params.real("alpha_min") > params.real("alpha_max"))
    throw InputError("parameter 'alpha_min' must not exceed 'alpha_max'");
  const int dim = static_cast<int>(params.integer("dim"));
  if (std::find(problem.dims.begin(), problem.dims.end(), dim) == problem.dims.end())
    throw InputError("parameter 'dim' = " + std::to_string(dim) + " is not supported by problem " + problem.name);
  const double in_snapshot = opt.restart_from.empty() ? 0.0 : static_cast<double>(snapshot_particle_count(opt.restart_from));
  const SizeEstimate size = estimate_run_size(problem, params, in_snapshot);
  check_run_size(size, opt.max_memory);
  return size;
}

template <int D>
void dry_run_dim(const Problem& problem, const ParamSet& params, const RunOptions& opt, DryRun& d) {
  Simulation<D> sim;
  start_simulation(scene_fns<D>(problem), params, opt, sim);
  d.particles = static_cast<double>(sim.particles.size());
  d.dt0 = sim.dt_next;
}

}  // namespace

template <int D>
void set_up_scene(const Problem& problem, ParamSet params, Simulation<D>& sim) {
  resolve_run_defaults(problem, params);
  configure_solver(sim, params, RunOptions{});
  scene_fns<D>(problem).setup(params, sim, true);
  const std::string bad = first_invalid_field(sim.particles, "initial conditions: gas", false);
  if (!bad.empty()) throw InputError(bad);
}
template void set_up_scene<1>(const Problem&, ParamSet, Simulation<1>&);
template void set_up_scene<2>(const Problem&, ParamSet, Simulation<2>&);
template void set_up_scene<3>(const Problem&, ParamSet, Simulation<3>&);

DryRun dry_run(const Problem& problem, ParamSet params, const RunOptions& opt) {
  if (!opt.restart_from.empty()) throw InputError("--dry-run sets up a fresh run: it cannot be combined with --restart or --resume");
  const SizeEstimate size = checked_size(problem, params, opt);
  DryRun d;
  d.dim = static_cast<int>(params.integer("dim"));
  d.particles_bound = size.particles;
  d.bytes = size.bytes;
  if (d.dim == 1) dry_run_dim<1>(problem, params, opt, d);
  else if (d.dim == 2) dry_run_dim<2>(problem, params, opt, d);
  else dry_run_dim<3>(problem, params, opt, d);
  // Split children have h 2^(-1/dim) of their parent's at the same density, and the Courant step
  // follows h: the finest level steps 2^(-levels/dim) as long as the lattice did at t = 0.
  if (params.has("apr.levels") && params.integer("apr.levels") > 0 && params.text("apr.mode") == "refine")
    d.dt_refinement = std::pow(2.0, -static_cast<double>(params.integer("apr.levels")) / d.dim);
  d.t_end = params.real("t_end");
  d.dt0 = std::min(d.dt0, params.real("dt_max"));
  d.expected_steps = d.dt0 > 0 ? std::ceil(d.t_end / (d.dt0 * d.dt_refinement)) : 0.0;
  d.expected_updates = d.particles_bound * d.expected_steps;
  // Particles within R h of one on a lattice of unit spacing, h = h_fact: the volume of the ball of
  // radius R h_fact in dim dimensions (2 x, pi x^2, 4/3 pi x^3).
  const double reach = kernels::support_radius(kernels::parse_kernel(params.text("kernel"))) * params.real("h_fact");
  const double ball[] = {0.0, 2.0, kernels::kPi, 4.0 / 3.0 * kernels::kPi};
  d.neighbours = ball[d.dim] * std::pow(reach, d.dim);
  d.expected_pairs = d.expected_updates * d.neighbours;
  return d;
}

json execute_run(const Problem& problem, ParamSet params, const RunOptions& opt) {
  // Refused before anything is written, so an earlier run's files stay as they were.
  const SizeEstimate size = checked_size(problem, params, opt);
  const int dim = static_cast<int>(params.integer("dim"));
  const fs::path dir(opt.out_dir);
  const bool root = opt.decomposition.rank == 0;  // over several processes rank 0 alone writes
  std::ofstream log;
  if (root) {
    fs::create_directories(dir);
    write_atomically(dir / "params.toml", params.to_toml());
    log.open(dir / "log.txt", opt.resume ? std::ios::app : std::ios::trunc);
  }
  log << "aprsph " << build_commit() << " problem " << problem.name << " label " << opt.label << " threads "
      << omp_get_max_threads();
  if (opt.decomposition.active()) log << " processes " << opt.decomposition.size;
  log << "\n";
  log << "estimated " << size.particles << " particles, " << format_bytes(size.bytes) << "\n";
  json result = {{"schema", "aprsph-result/1"},   {"problem", problem.name}, {"label", opt.label},
                 {"variant", opt.variant},        {"resolution", opt.resolution}, {"dim", dim},
                 {"commit", build_commit()},      {"build", build_id()},
                 {"parameters", params.resolved_text()}, {"status", "ok"}, {"error", nullptr}};
  if (!opt.defect_name.empty()) result["injected_defect"] = opt.defect_name;
  const auto record_stop = [&](const char* status, const std::string& what) {
    result["status"] = status;
    result["error"] = what;
    if (!result.contains("metrics")) result["metrics"] = json::object();
    if (!result.contains("snapshots")) result["snapshots"] = json::array();
    log << status << ": " << what << "\n";
  };
  try {
    if (dim == 1) run_dim<1>(problem, params, opt, result, log);
    else if (dim == 2) run_dim<2>(problem, params, opt, result, log);
    else run_dim<3>(problem, params, opt, result, log);
  } catch (const StabilityError& e) {
    record_stop("failed", e.what());
  } catch (const Interrupted& e) {
    record_stop("interrupted", e.what());
    result["signal"] = e.signal;
  }
  if (root) write_atomically(dir / "result.json", result.dump(1) + "\n");
  return result;
}

Interrupted::Interrupted(int sig, double t, long step, const std::string& snapshot)
    : std::runtime_error(std::string("interrupted by ") + signal_name(sig) + " at t = " + [&] {
        std::ostringstream os;
        os << t;
        return os.str();
      }() + ", step " + std::to_string(step) + "; wrote " + snapshot),
      signal(sig) {}

}  // namespace aprsph::verification
