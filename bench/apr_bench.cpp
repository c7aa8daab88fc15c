// aprsph-bench-apr: cost of the APR update (split + merge through a moving zone boundary) against N
// on a 3D periodic lattice, and its share of a full hydro step; prints a table, optionally JSON.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "solver/apr/apr.hpp"
#include "solver/core/process_memory.hpp"

using namespace aprsph;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// An n^3 lattice in the periodic unit cube, total mass 1, h = h_fact dx, a gentle shear flow.
void lattice(ParticleSet<3>& p, int n, double h_fact) {
  const double dx = 1.0 / n, m = 1.0 / (double(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec<3> x((i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx);
        p.append(x, Vec<3>(0.01 * std::sin(2 * M_PI * x[1]), 0.0, 0.0), m, h_fact * dx, 1.0);
      }
}

// One refined sphere (radius 0.25, a 6.5% volume) moving a lattice spacing per update, so a band
// of particles is split at its leading edge and merged at its trailing edge every update.
AprConfig<3> band_config(double dx) {
  AprConfig<3> cfg;
  AprRegion<3> r;
  r.kind = RegionKind::moving;
  r.centre = Vec<3>(0.5, 0.5, 0.5);
  r.velocity = Vec<3>(dx, 0.0, 0.0);  // per unit "time" = per update in the scaling runs
  r.inner_radius = 0.25;
  r.levels = 1;
  cfg.regions.push_back(r);
  return cfg;
}

struct ScalingRow {
  long n = 0;
  double seconds = 0.0;  // mean wall seconds per steady-state update
  long splits = 0, merges = 0;
};

// Times updates 2..(1 + reps) (the first makes the zone; later ones move its boundary band).
// The tree is rebuilt before each update outside the timer, as Simulation has one ready.
ScalingRow time_scaling(int side, int reps) {
  ParticleSet<3> p;
  lattice(p, side, 1.2);
  Box<3> box;
  box.periodic = {true, true, true};
  auto cfg = band_config(1.0 / side);
  NeighbourTree<3> tree;
  tree.build(p.pos, p.h, box);
  apr_update(p, box, cfg, 0.0, &tree);
  ScalingRow row;
  for (int r = 1; r <= reps; ++r) {
    tree.build(p.pos, p.h, box);
    const double t0 = now();
    const AprLedger l = apr_update(p, box, cfg, double(r), &tree);
    row.seconds += now() - t0;
    row.splits += l.splits;
    row.merges += l.merges;
  }
  row.n = long(side) * side * side;
  row.seconds /= reps;
  return row;
}

struct ShareRow {
  long n = 0;
  double step_seconds = 0.0, apr_seconds = 0.0;
  long splits = 0, merges = 0;
  // Peak resident set while the simulation is built and stepped, less the resident set before, over
  // the particles at the end; the same lattice without the APR module beside it.
  double bytes_per_particle = 0.0, bytes_per_particle_no_apr = 0.0;
};

// The lattice in a periodic Simulation<3> with Wendland C2 at h_fact 1.2, no modules yet.
void lattice_simulation(Simulation<3>& sim, int side) {
  sim.box.periodic = {true, true, true};
  sim.hydro.kernel = kernels::KernelKind::wendland2;
  sim.hydro.h_fact = 1.2;
  lattice(sim.particles, side, sim.hydro.h_fact);
}

// Bytes per particle of `steps` steps of the lattice simulation without APR.
double plain_bytes(int side, int steps) {
  reset_peak_resident_set();
  const double rss0 = process_status_bytes("VmRSS");
  Simulation<3> sim;
  lattice_simulation(sim, side);
  sim.initialise();
  for (int s = 0; s < steps; ++s) sim.step();
  return (process_status_bytes("VmHWM") - rss0) / double(sim.particles.size());
}

// A Simulation<3> with Wendland C2 and the APR module; the first step makes the zone, the next
// `steps` are timed in full. The module's share is its own "apr" timer plus the "remap" that its
// new and removed particles cost the Simulation (carrying each particle's timestep state over).
ShareRow time_share(int side, int steps) {
  reset_peak_resident_set();
  const double rss0 = process_status_bytes("VmRSS");
  Simulation<3> sim;
  lattice_simulation(sim, side);
  auto cfg = band_config(1.0 / side);
  auto module = std::make_unique<Apr<3>>(cfg);
  Apr<3>* apr = module.get();
  sim.add_module(std::move(module));
  sim.initialise();
  sim.step();
  // Move the region a lattice spacing per step whatever the step length.
  apr->config().regions[0].velocity = Vec<3>(1.0 / side / sim.dt_next, 0.0, 0.0);
  apr->config().regions[0].centre -= apr->config().regions[0].velocity * sim.time;
  auto apr_time = [&] { return sim.timers.seconds["apr"] + sim.timers.seconds["remap"]; };
  const double apr0 = apr_time();
  const std::size_t e0 = apr->ledger().entries().size();
  const double t0 = now();
  for (int s = 0; s < steps; ++s) sim.step();
  ShareRow row;
  row.n = long(side) * side * side;
  row.step_seconds = (now() - t0) / steps;
  row.apr_seconds = (apr_time() - apr0) / steps;
  for (std::size_t e = e0; e < apr->ledger().entries().size(); ++e)
    row.splits += apr->ledger().entries()[e].splits, row.merges += apr->ledger().entries()[e].merges;
  row.bytes_per_particle = (process_status_bytes("VmHWM") - rss0) / double(sim.particles.size());
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  long max_n = 1000000;
  std::string json;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--max-n" && a + 1 < argc) max_n = std::atol(argv[++a]);
    else if (arg == "--json" && a + 1 < argc) json = argv[++a];
    else {
      std::fprintf(stderr, "usage: aprsph-bench-apr [--max-n N] [--json FILE]\n");
      return arg == "--help" ? 0 : 2;
    }
  }
  std::vector<ScalingRow> scaling;
  double worst_ratio = 0.0;
  std::printf("APR update, 3D periodic lattice, refined sphere r = 0.25 moving dx per update\n");
  std::printf("%10s %12s %10s %10s %14s\n", "N", "s/update", "splits", "merges", "growth per 4xN");
  for (const int side : {29, 46, 74, 100}) {
    if (long(side) * side * side > max_n) break;
    scaling.push_back(time_scaling(side, 4));
    const auto& r = scaling.back();
    // Cost growth scaled to a factor 4 in N: (t2/t1)^(ln 4 / ln(N2/N1)); O(N log N) gives ~4.3.
    double ratio = 0.0;
    if (scaling.size() > 1) {
      const auto& q = scaling[scaling.size() - 2];
      ratio = std::pow(r.seconds / q.seconds, std::log(4.0) / std::log(double(r.n) / q.n));
      worst_ratio = std::max(worst_ratio, ratio);
    }
    std::printf("%10ld %12.5f %10ld %10ld %14s\n", r.n, r.seconds, r.splits / 4, r.merges / 4,
                scaling.size() > 1 ? std::to_string(ratio).substr(0, 5).c_str() : "-");
  }
  if (scaling.size() > 1)
    std::printf("worst cost growth per 4x N: %.2f (target <= 5, O(N log N))\n", worst_ratio);
  std::vector<ShareRow> share;
  std::printf("\nShare of a Simulation<3>::step (Wendland C2, h_fact 1.2)\n");
  std::printf("%10s %12s %12s %8s %10s %10s %8s %8s\n", "N", "s/step", "apr s/step", "share", "splits", "merges",
              "B/part", "no APR");
  for (const int side : {46, 100}) {
    if (long(side) * side * side > max_n) break;
    share.push_back(time_share(side, 2));
    share.back().bytes_per_particle_no_apr = plain_bytes(side, 3);
    const auto& r = share.back();
    std::printf("%10ld %12.4f %12.5f %7.2f%% %10ld %10ld %8.0f %8.0f\n", r.n, r.step_seconds, r.apr_seconds,
                100.0 * r.apr_seconds / r.step_seconds, r.splits / 2, r.merges / 2, r.bytes_per_particle,
                r.bytes_per_particle_no_apr);
  }
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\n  \"benchmark\": \"apr\",\n  \"scaling\": [";
    for (std::size_t i = 0; i < scaling.size(); ++i)
      f << (i ? ",\n" : "\n") << "    {\"n\": " << scaling[i].n << ", \"seconds_per_update\": " << scaling[i].seconds
        << ", \"splits_per_update\": " << scaling[i].splits / 4 << ", \"merges_per_update\": " << scaling[i].merges / 4
        << "}";
    f << "\n  ],\n  \"worst_growth_per_4x_n\": " << worst_ratio << ",\n  \"step_share\": [";
    for (std::size_t i = 0; i < share.size(); ++i)
      f << (i ? ",\n" : "\n") << "    {\"n\": " << share[i].n << ", \"kernel\": \"wendland2\", \"step_seconds\": "
        << share[i].step_seconds << ", \"apr_seconds\": " << share[i].apr_seconds
        << ", \"share\": " << share[i].apr_seconds / share[i].step_seconds
        << ", \"bytes_per_particle\": " << share[i].bytes_per_particle
        << ", \"bytes_per_particle_no_apr\": " << share[i].bytes_per_particle_no_apr << "}";
    f << "\n  ]\n}\n";
    if (!f) {
      std::fprintf(stderr, "cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}
