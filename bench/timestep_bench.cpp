// aprsph-bench-timestep: cost of an individual-timestep substep against the fraction of active
// particles, depth of the bin hierarchy on a centrally concentrated (hot-core) setup, and the
// speed-up of individual over global timesteps when a small region sets the shortest step.
// Usage: aprsph-bench-timestep [n_per_side=46] [blocks=2] [sections=substep,deep,speedup]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "solver/driver/simulation.hpp"

using namespace aprsph;

namespace {

// A 3D periodic cubic lattice at rho = 1, cold, with a hot core holding `core_fraction` of the
// particles (sound speed `contrast` times the ambient one): the core sets the shortest step.
Simulation<3> hot_core(int n, double core_fraction, double contrast, bool individual, bool limiter) {
  Simulation<3> sim;
  sim.box.lo = Vec<3>::Constant(-0.5);
  sim.box.hi = Vec<3>::Constant(0.5);
  sim.box.periodic.fill(true);
  const double dx = 1.0 / n, m = dx * dx * dx;
  const double r_core = std::cbrt(core_fraction * 3.0 / (4.0 * M_PI));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec<3> x = sim.box.lo + dx * Vec<3>(i + 0.5, j + 0.5, k + 0.5);
        const double u = x.norm() < r_core ? 1e-2 * contrast * contrast : 1e-2;
        sim.particles.append(x, Vec<3>::Zero(), m, 1.2 * dx, u);
        sim.particles.alpha.back() = 1.0;
      }
  sim.hydro.h_fact = 1.2;
  sim.integrator.individual_timesteps = individual;
  sim.integrator.limiter = limiter;
  return sim;
}

// The core fraction whose active set (the core plus a rim of about 5 spacings, where the hot
// core's signal speed shortens the step: measured at 46^3) is `active` of the particles.
double core_for_active(int n, double active) {
  const double r_active = std::cbrt(active * 3.0 / (4.0 * M_PI)) * n;  // in particle spacings
  const double r_core = std::max(1.5, r_active - 5.0) / n;
  return 4.0 * M_PI / 3.0 * r_core * r_core * r_core;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Mean wall time and mean per-stage times of a set of substeps (or steps).
struct Cost {
  double seconds = 0.0;
  int count = 0;
  std::map<std::string, double> stages;
  void add(double s, const std::map<std::string, double>& st) {
    seconds += s;
    ++count;
    for (const auto& [k, v] : st) stages[k] += v;
  }
  double mean() const { return count ? seconds / count : NAN; }
  void print_stages() const {
    std::printf("    stages (ms):");
    for (const auto& [k, v] : stages)
      if (v / count > 1e-4) std::printf(" %s %.2f", k.c_str(), 1e3 * v / count);
    std::printf("\n");
  }
};

// One global step of the same setup: the reference a full substep is compared with.
Cost global_step_cost(int n, double frac, int steps) {
  auto sim = hot_core(n, frac, 8.0, false, false);
  sim.initialise();
  Cost c;
  for (int s = 0; s < steps; ++s) {
    const auto before = sim.timers.seconds;
    const auto t0 = std::chrono::steady_clock::now();
    sim.step();
    const double wall = seconds_since(t0);
    auto st = sim.timers.seconds;
    for (const auto& [k, v] : before) st[k] -= v;
    c.add(wall, st);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 46;
  const int blocks = argc > 2 ? std::atoi(argv[2]) : 2;
  if (n < 8 || blocks < 1) {
    std::fprintf(stderr, "usage: aprsph-bench-timestep [n_per_side >= 8, default 46] [blocks >= 1, default 2] "
                         "[sections: any of substep,deep,speedup]\n");
    return 2;
  }
  const std::string sections = argc > 3 ? argv[3] : "substep,deep,speedup";
  auto wanted = [&](const char* name) { return sections.find(name) != std::string::npos; };
  const long total = static_cast<long>(n) * n * n;
  std::printf("# aprsph-bench-timestep: %ld particles (%d^3), %d blocks per case\n", total, n, blocks);

  // 1. Substep cost against active fraction: hot cores (contrast 8, 3 bins) sized so about 1% and
  // 10% of the particles are active in the short substeps, limiter off so the active set is the
  // core and its rim; the last substep of a block is the full one (100% active). A global step of
  // the same setup is the reference for the full substep.
  if (wanted("substep")) {
    std::printf("\n## substep cost against active fraction (limiter off, contrast 8)\n");
    std::printf("%-10s %12s %14s %14s\n", "core", "active_frac", "substep_s", "rel_to_full");
    for (double target : {0.01, 0.1}) {
      const double frac = core_for_active(n, target);
      auto sim = hot_core(n, frac, 8.0, true, false);
      sim.initialise();
      sim.step();  // warm-up block (bins settle)
      sim.record_substeps = true;
      for (int b = 0; b < blocks; ++b) sim.step();
      std::map<long, Cost> by_active;
      for (const auto& r : sim.substep_log) by_active[r.active].add(r.seconds, r.stages);
      const double full = by_active.count(total) ? by_active[total].mean() : NAN;
      for (const auto& [a, c] : by_active) {
        std::printf("%-10.4f %12.4f %14.5f %14.4f\n", frac, static_cast<double>(a) / total, c.mean(),
                    c.mean() / full);
        c.print_stages();
      }
    }
    const Cost g = global_step_cost(n, 0.01, blocks + 1);
    std::printf("global step (core 1%%): %.5f s\n", g.mean());
    g.print_stages();
  }

  // 2. Deep hierarchy: a contrast of 256 (8 bins) with the limiter.
  if (wanted("deep")) {
    std::printf("\n## deep hierarchy (core 0.5%%, contrast 256, limiter on)\n");
    auto sim = hot_core(n, 0.005, 256.0, true, true);
    sim.initialise();
    for (int b = 0; b < blocks; ++b) sim.step();
    const auto c = sim.bin_counts();
    std::printf("bins in use %zu, max bin %ld, substeps %ld, woken %ld\nparticles per bin:", c.size(),
                sim.timers.counts["max_bin"], sim.timers.counts["substeps"], sim.timers.counts["woken"]);
    for (long k : c) std::printf(" %ld", k);
    std::printf("\n");
  }

  // 3. Speed-up: the same physical time with global and with individual steps (limiter on).
  if (!wanted("speedup")) return 0;
  std::printf("\n## speed-up of individual over global timesteps (core 1%%, contrast 16)\n");
  double t_end = 0.0, wall_ind = 0.0, wall_glob = 0.0;
  long upd_ind = 0, upd_glob = 0;
  {
    auto sim = hot_core(n, 0.01, 16.0, true, true);
    sim.initialise();
    const auto t0 = std::chrono::steady_clock::now();
    for (int b = 0; b < blocks; ++b) sim.step();
    wall_ind = seconds_since(t0);
    t_end = sim.time;
    upd_ind = sim.particle_updates;
  }
  {
    auto sim = hot_core(n, 0.01, 16.0, false, true);
    sim.initialise();
    const auto t0 = std::chrono::steady_clock::now();
    while (sim.time < t_end * (1 - 1e-12)) sim.step(t_end - sim.time);
    wall_glob = seconds_since(t0);
    upd_glob = sim.particle_updates;
  }
  std::printf("t_end %.4e: global %.3f s (%ld updates), individual %.3f s (%ld updates), speed-up %.2fx\n", t_end,
              wall_glob, upd_glob, wall_ind, upd_ind, wall_glob / wall_ind);
  return 0;
}
