// aprsph-bench-mpi: 3D Sod (sod_shock in Phantom's setup, global steps) decomposed over the
// processes of mpiexec, each with --threads OpenMP threads. For each lattice size it prints the
// time per particle-step of the whole run (the slowest process's wall time), the share of the
// exchanges in it, the ghosts per owned particle and the bytes each process sent per step, against
// the particles per process: the figures a scaling model needs. Built when MPI is found.
//   mpiexec -n 2 aprsph-bench-mpi --threads 1 [--nx 64,128] [--steps 10] [--json FILE]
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


}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int threads = 1, steps = 10;
  std::vector<long> nxs = {64, 128};
  std::string json_path;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        if (rank == 0) std::fprintf(stderr, "aprsph-bench-mpi: %s needs a value\n", arg.c_str());
        MPI_Abort(MPI_COMM_WORLD, 2);
      }
      return argv[++a];
    };
    if (arg == "--threads") threads = std::stoi(value());
    else if (arg == "--steps") steps = std::stoi(value());
    else if (arg == "--nx") nxs = parse_list(value());
    else if (arg == "--json") json_path = value();
    else {
      if (rank == 0) std::fprintf(stderr, "aprsph-bench-mpi: unknown option %s\n", arg.c_str());
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
  }
  omp_set_num_threads(threads);
  nlohmann::json out = {{"processes", size}, {"threads", threads}, {"steps", steps}, {"runs", nlohmann::json::array()}};
  if (rank == 0)
    std::printf("3D Sod (Phantom's setup, gamma 5/3), %d processes x %d threads, %d steps\n"
                "%8s %10s %12s %14s %12s %14s %16s\n",
                size, threads, steps, "nx", "particles", "per process", "us/part-step", "exchange %", "ghosts/owned",
                "MB sent/step");
  for (long nx : nxs) {
    const Problem& sod = find_problem("sod_shock");
    ParamSet params = problem_params(sod);
    for (const std::string& o : {std::string("dim=3"), "nx=" + std::to_string(nx), std::string("gamma=1.6666666666666667"),
                                 std::string("n_snapshots=0")})
      params.set_override(o);
    Simulation<3> sim;
    set_up_scene(sod, params, sim);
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
    const double ghost_ratio = all_reduce(ghosts / steps, MPI_SUM) / n_total;
    const double mb_per_step = all_reduce((dom->bytes_sent() - bytes0) / steps, MPI_MAX) / 1e6;
    const double us = 1e6 * wall / (n_total * steps);
    if (rank == 0)
      std::printf("%8ld %10.0f %12.0f %14.3f %12.1f %14.3f %16.3f\n", nx, n_total, n_total / size, us,
                  100.0 * exchange / wall, ghost_ratio, mb_per_step);
    out["runs"].push_back({{"nx", nx},
                           {"particles", n_total},
                           {"particles_per_process", n_total / size},
                           {"us_per_particle_step", us},
                           {"exchange_share", exchange / wall},
                           {"ghosts_per_owned", ghost_ratio},
                           {"mb_sent_per_step_max", mb_per_step}});
  }
  if (rank == 0 && !json_path.empty()) {
    const std::string tmp = json_path + ".tmp";
    std::ofstream(tmp) << out.dump(2) << "\n";
    std::rename(tmp.c_str(), json_path.c_str());
  }
  MPI_Finalize();
  return 0;
}
