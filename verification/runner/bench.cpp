// Throughput benchmark. Timings come from the Simulation's stage timers over `steps` steps.
#include "verification/runner/bench.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "solver/core/error.hpp"
#include "solver/core/process_memory.hpp"
#include "verification/registry.hpp"
#include "verification/runner/run_loop.hpp"

namespace aprsph::verification {

using nlohmann::json;

Simulation<3> bench_lattice(int n, const std::string& kernel, double h_fact) {
  Simulation<3> sim;
  sim.box.periodic = {true, true, true};
  sim.hydro.kernel = kernels::parse_kernel(kernel);
  sim.hydro.h_fact = h_fact;
  const double dx = 1.0 / n, m = dx * dx * dx;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec<3> x((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx);
        const Vec<3> v(1e-3 * std::sin(2 * M_PI * x[0]), 0, 0);
        sim.particles.append(x, v, m, h_fact * dx, 1.5);
      }
  return sim;
}

namespace {

double stage(const Simulation<3>& s, const char* name) {
  auto it = s.timers.seconds.find(name);
  return it == s.timers.seconds.end() ? 0.0 : it->second;
}

// Phantom's figures for the side-by-side 3D Sod table, quoted from the performance issue (Phantom
// at commit f68ddd74, gfortran 12 -O3 with OpenMP, 2 threads, on a 2-core machine of this kind,
// idle): its time per particle-step, steps and L1 errors at t = 0.2 (none quoted with Wendland C2).
// The issue does not list Phantom's options. Phantom's documented default input sets the minimum of
// its viscosity switch to alpha = 1, aprsph's default floor is alpha_min = 0, and with the floor at 1
// aprsph takes Phantom's number of steps (307 against 310), so the table runs the quintic both ways.
struct PhantomFigures {
  const char* kernel;
  double h_fact, alpha_min;
  double us_per_particle_step, steps, l1_rho, l1_vx;
};
constexpr PhantomFigures kPhantom[] = {{"quintic", 1.0, 0.0, 11.9, 310, 3.85e-3, 5.42e-3},
                                       {"quintic", 1.0, 1.0, 11.9, 310, 3.85e-3, 5.42e-3},
                                       {"wendland2", 1.3, 0.0, NAN, NAN, NAN, NAN}};

// One 3D sod_shock run with `overrides`, kernel and h_fact, in a temporary folder removed after it;
// its result.json (a run that did not finish is an error).
json run_sod(const std::vector<std::string>& overrides, const std::string& kernel, double h_fact) {
  const Problem& sod = find_problem("sod_shock");
  ParamSet p = problem_params(sod);
  for (const std::string& s : overrides) p.set_override(s);
  p.set_override("dim=3");
  p.set_override("n_snapshots=0");
  p.set_override("kernel=" + kernel);
  p.set_text("h_fact", std::to_string(h_fact), "bench");
  RunOptions ro;
  ro.out_dir = (std::filesystem::temp_directory_path() / "aprsph_bench_sod").string();
  ro.progress = false;
  const json r = execute_run(sod, p, ro);
  std::filesystem::remove_all(ro.out_dir);
  if (r["status"] != "ok") throw StabilityError("bench Sod run failed: " + r["error"].get<std::string>());
  return r;
}

// 3D Sod in Phantom's setup (sod_shock's d3_phantom runs: nx 128, 82 944 particles, gamma 5/3) to
// t = 0.2 with each row of kPhantom. "t ratio" compares time to solution: our wall time against
// Phantom's steps x N x its time per particle-step.
json phantom_table() {
  json rows = json::array();
  std::printf("\n3D Sod, Phantom's setup, t = 0.2, %d threads (Phantom: 2 threads, quoted)\n", omp_get_max_threads());
  std::printf("%-10s %6s %5s %8s %6s %10s %10s %12s %8s | %8s %6s %10s %10s %8s %8s\n", "kernel", "h_fact", "a_min",
              "N", "steps", "L1(rho)", "L1(v_x)", "us/(N step)", "wall s", "Phantom", "steps", "L1(rho)", "L1(v_x)",
              "ratio", "t ratio");
  for (const auto& ph : kPhantom) {
    const json r = run_sod({"nx=128", "gamma=1.6666666666666667", "alpha_min=" + std::to_string(ph.alpha_min)},
                           ph.kernel, ph.h_fact);
    const json& m = r["metrics"];
    const double n = r["n_particles"].get<double>(), steps = m["steps"].get<double>();
    const double us = 1e6 / m["updates_per_second"].get<double>(), wall = m["wall_seconds"].get<double>();
    const double phantom_wall = ph.steps * n * ph.us_per_particle_step * 1e-6;
    std::printf("%-10s %6.2f %5.1f %8.0f %6.0f %10.3e %10.3e %12.3f %8.1f | %8.1f %6.0f %10.3e %10.3e %8.2f %8.2f\n",
                ph.kernel, ph.h_fact, ph.alpha_min, n, steps, m["rho_l1"].get<double>(), m["v_l1"].get<double>(), us,
                wall, ph.us_per_particle_step, ph.steps, ph.l1_rho, ph.l1_vx, us / ph.us_per_particle_step,
                wall / phantom_wall);
    rows.push_back({{"kernel", ph.kernel}, {"h_fact", ph.h_fact}, {"alpha_min", ph.alpha_min}, {"n_particles", n},
                    {"steps", steps}, {"rho_l1", m["rho_l1"]}, {"v_l1", m["v_l1"]}, {"us_per_particle_step", us},
                    {"wall_seconds", wall}, {"cpu_seconds", m.value("cpu_seconds", NAN)},
                    {"phantom", {{"us_per_particle_step", ph.us_per_particle_step}, {"steps", ph.steps},
                                 {"rho_l1", ph.l1_rho}, {"v_l1", ph.l1_vx}, {"wall_seconds", phantom_wall}}}});
  }
  return rows;
}

}  // namespace

int run_bench(const BenchOptions& opt) {
  json out = {{"threads", omp_get_max_threads()}, {"compiler", build_compiler()}, {"flags", build_flags()},
              {"commit", build_commit()}, {"kernel", opt.kernel}, {"h_fact", opt.h_fact}, {"lattice", json::array()}};
  std::printf("aprsph bench: %d threads, %s, flags '%s', kernel %s, h_fact %g\n", omp_get_max_threads(),
              build_compiler().c_str(), build_flags().c_str(), opt.kernel.c_str(), opt.h_fact);
  // Bytes per particle: the peak resident set while the lattice is built and stepped, less the
  // resident set before, over N (the process's own code and libraries left out).
  std::printf("%10s %14s %14s %14s %10s %12s %9s\n", "N", "density/s", "force/s", "step/s", "s/step",
              "us/(N step)", "B/part");
  for (double target : opt.sizes) {
    const int n = std::max(4, static_cast<int>(std::lround(std::cbrt(target))));
    reset_peak_resident_set();
    const double rss0 = process_status_bytes("VmRSS");
    auto sim = bench_lattice(n, opt.kernel, opt.h_fact);
    sim.initialise();
    sim.timers.seconds.clear();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < opt.steps; ++s) sim.step();
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double N = static_cast<double>(sim.particles.size());
    const double bytes = (process_status_bytes("VmHWM") - rss0) / N;
    const double upd = N * opt.steps;
    const double dens = upd / stage(sim, "density"), force = upd / stage(sim, "force"), step = upd / total;
    std::printf("%10.0f %14.4g %14.4g %14.4g %10.3f %12.3f %9.0f\n", N, dens, force, step, total / opt.steps,
                1e6 / step, bytes);
    // Each stage's share of the step (what the stage timers do not cover is "other").
    std::printf("%10s stages:", "");
    double covered = 0.0;
    json shares;
    for (const auto& [name, sec] : sim.timers.seconds) {
      covered += sec;
      shares[name] = sec / total;
      if (sec / total >= 0.001) std::printf(" %s %.1f%%", name.c_str(), 100.0 * sec / total);
    }
    shares["other"] = std::max(0.0, 1.0 - covered / total);
    std::printf(" other %.1f%%\n", 100.0 * shares["other"].get<double>());
    out["lattice"].push_back({{"n_particles", N}, {"density_updates_per_second", dens},
                              {"force_updates_per_second", force}, {"step_updates_per_second", step},
                              {"seconds_per_step", total / opt.steps}, {"stages", sim.timers.seconds},
                              {"stage_shares", shares}, {"bytes_per_particle", bytes}});
  }
  if (!opt.skip_sod) {
    const json r = run_sod({"layout=closepacked", "max_steps=" + std::to_string(std::max(opt.steps, 5))},
                           opt.kernel, opt.h_fact);
    const double ups = r["metrics"]["updates_per_second"].get<double>();
    std::printf("3D Sod (Phantom layout, %zu particles): %.4g particle updates per second per step\n",
                r["n_particles"].get<std::size_t>(), ups);
    out["sod3d"] = {{"n_particles", r["n_particles"]}, {"updates_per_second", ups},
                    {"steps", r["metrics"]["steps"]}, {"wall_seconds", r["metrics"]["wall_seconds"]}};
  }
  if (opt.phantom_table) out["sod3d_phantom"] = phantom_table();
  if (!opt.json_path.empty()) {
    std::ofstream f(opt.json_path + ".tmp");
    f << out.dump(1) << "\n";
    f.close();
    std::filesystem::rename(opt.json_path + ".tmp", opt.json_path);
  }
  return 0;
}

}  // namespace aprsph::verification
