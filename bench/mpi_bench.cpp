// aprsph-bench-mpi: global steps of 3D scenes decomposed over the processes of mpiexec, each with
// --threads OpenMP threads: periodic cubic lattices of n^3 particles (the hydro bench's, Wendland C2
// at h_fact 1.3) and 3D Sod in Phantom's setup (quintic, h_fact 1.0, gamma 5/3; nx 128 is its
// 82 944 particles). For each it prints the time per particle-step (the slowest process's wall
// time), the share of the exchanges in it (waiting for the slowest process included), the ghosts
// per owned particle and the bytes the busiest process sent per step, against the particles per
// process: the figures a scaling model needs. Built when MPI is found.
//   mpiexec -n 2 aprsph-bench-mpi --threads 1 [--lattice 46,100] [--nx 128] [--steps 5] [--json FILE]
#include <mpi.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "solver/mpi/mpi_domain.hpp"
#include "verification/registry.hpp"
#include "verification/runner/bench.hpp"
#include "verification/runner/run_loop.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

std::vector<long> parse_list(const std::string& s) {
  std::vector<long> v;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stol(item));
  return v;
}


struct Figures {
  double particles, us, exchange_share, ghosts_per_owned, mb_per_step;
};

// `steps` global steps of sim decomposed over the world's processes.
Figures measure(Simulation<3>& sim, int steps) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const double n_total = static_cast<double>(sim.particles.size());
  auto dom = std::make_shared<MpiDomain<3>>(MPI_COMM_WORLD);
  dom->take_share(sim.particles, sim.box);
  sim.domain = dom;
  sim.initialise();
  const double bytes0 = dom->bytes_sent();
  sim.timers = {};
  double ghosts = 0.0;
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    sim.step();
    ghosts += static_cast<double>(dom->ghosts());
  }
  const double wall = all_reduce(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), MPI_MAX);
  const double exchange = all_reduce(sim.timers.seconds["exchange"], MPI_MAX);
  return {n_total, 1e6 * wall / (n_total * steps), exchange / wall, all_reduce(ghosts / steps, MPI_SUM) / n_total,
          all_reduce((dom->bytes_sent() - bytes0) / steps, MPI_MAX) / 1e6};
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int threads = 1, steps = 5;
  std::vector<long> lattices = {46}, nxs = {128};
  std::string json_path;
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      if (a + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      const std::string value = argv[++a];
      if (arg == "--threads") threads = std::stoi(value);
      else if (arg == "--steps") steps = std::stoi(value);
      else if (arg == "--lattice") lattices = parse_list(value);
      else if (arg == "--nx") nxs = parse_list(value);
      else if (arg == "--json") json_path = value;
      else throw std::invalid_argument("unknown option " + arg);
    }
    for (long n : lattices)
      if (n < 2 || n > 1000) throw std::invalid_argument("--lattice sizes must be in [2, 1000]");
    for (long nx : nxs)
      if (nx < 8 || nx > 1048576) throw std::invalid_argument("--nx must be in [8, 1048576] (sod_shock's nx)");
  } catch (const std::exception& e) {
    if (rank == 0) std::fprintf(stderr, "aprsph-bench-mpi: %s\n", e.what());
    MPI_Finalize();
    return 2;
  }
  omp_set_num_threads(threads);
  nlohmann::json out = {{"processes", size}, {"threads", threads}, {"steps", steps}, {"runs", nlohmann::json::array()}};
  if (rank == 0)
    std::printf("%d processes x %d threads, %d global steps each\n%-22s %10s %12s %14s %11s %13s %13s\n", size,
                threads, steps, "scene", "particles", "per process", "us/part-step", "exchange %", "ghosts/owned",
                "MB sent/step");
  auto report = [&](const std::string& scene, const Figures& f) {
    if (rank == 0)
      std::printf("%-22s %10.0f %12.0f %14.3f %11.1f %13.3f %13.3f\n", scene.c_str(), f.particles, f.particles / size,
                  f.us, 100.0 * f.exchange_share, f.ghosts_per_owned, f.mb_per_step);
    out["runs"].push_back({{"scene", scene},
                           {"particles", f.particles},
                           {"particles_per_process", f.particles / size},
                           {"us_per_particle_step", f.us},
                           {"exchange_share", f.exchange_share},
                           {"ghosts_per_owned", f.ghosts_per_owned},
                           {"mb_sent_per_step_max", f.mb_per_step}});
  };
  for (long n : lattices) {
    Simulation<3> sim = bench_lattice(static_cast<int>(n), "wendland2", 1.3);
    report("lattice " + std::to_string(n) + "^3", measure(sim, steps));
  }
  for (long nx : nxs) {
    const Problem& sod = find_problem("sod_shock");
    ParamSet params = problem_params(sod);
    for (const std::string& o : {std::string("dim=3"), "nx=" + std::to_string(nx), std::string("gamma=1.6666666666666667"),
                                 std::string("n_snapshots=0")})
      params.set_override(o);
    Simulation<3> sim;
    set_up_scene(sod, params, sim);
    report("Sod nx " + std::to_string(nx), measure(sim, steps));
  }
  if (rank == 0 && !json_path.empty()) {
    const std::string tmp = json_path + ".tmp";
    std::ofstream(tmp) << out.dump(2) << "\n";
    std::rename(tmp.c_str(), json_path.c_str());
  }
  MPI_Finalize();
  return 0;
}
