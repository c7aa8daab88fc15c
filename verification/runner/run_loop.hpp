// Runs one problem configuration: set-up, stepping to t_end with measurements, snapshots,
// conservation rows and stability gates; writes result.json, params.toml and log.txt. A run can
// continue from a snapshot (restart, into a new directory) or in its own directory from its
// newest snapshot (resume), and stops cleanly on SIGINT/SIGTERM with a last snapshot.
#pragma once
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "solver/core/params.hpp"
#include "solver/driver/domain.hpp"
#include "solver/hydro/forces.hpp"
#include "verification/problem.hpp"

namespace aprsph::verification {

// A run decomposed over several processes (`aprsph-mpi`): each process's share of the domain,
// made once the dimension is known. Empty, the default: the run is this process's alone. Every
// process sets up the scene (or reads the snapshot) whole and keeps its share; conserved totals
// are summed over the processes; measurements and snapshots see every particle, gathered on rank
// 0, which alone writes the run's files.
struct Decomposition {
  std::function<std::shared_ptr<Domain<1>>()> d1;
  std::function<std::shared_ptr<Domain<2>>()> d2;
  std::function<std::shared_ptr<Domain<3>>()> d3;
  int rank = 0;
  int size = 1;
  bool active() const { return static_cast<bool>(d1); }
  template <int D>
  std::shared_ptr<Domain<D>> make() const {
    if constexpr (D == 1) return d1();
    else if constexpr (D == 2) return d2();
    else return d3();
  }
};

struct RunOptions {
  std::string out_dir;
  std::string label = "run";
  std::string variant = "uniform";
  double resolution = 0.0;
  std::string restart_from;  // snapshot to continue from (parameters come from it)
  // With restart_from (a snapshot in out_dir): continue that run in place, with its origin, its
  // series (rows after the snapshot dropped, then appended) and its snapshot numbering.
  bool resume = false;
  double max_memory = 0.0;   // bytes the run may need: 0 = the available memory, < 0 = no limit
  bool progress = true;      // progress bar on a terminal, plain lines otherwise
  // The only run in this process while it runs, so the process's CPU time is the run's
  // (cpu_seconds; `verify --jobs N` with N > 1 runs several at once and clears it).
  bool sole_run = true;
  InjectedDefects defects;   // test-only hook
  std::string defect_name;   // its name, recorded in result.json ("injected_defect") so no clean verify reuses it
  Decomposition decomposition;
};

// Full parameter set of a problem: common ones plus the problem's own.
ParamSet problem_params(const Problem& problem);
// The defaults that depend on other parameters, once the user's are in: the problem's dimension
// defaults, then the APR ones (resolve_apr_defaults); then validates. A value the user set wins.
void resolve_run_defaults(const Problem& problem, ParamSet& params);

// What `aprsph run --dry-run` prints: the scene set up (no step taken, nothing written) and the
// size and length of the run it would be.
struct DryRun {
  int dim = 0;
  double particles = 0.0;           // in the scene at t = 0
  double particles_bound = 0.0;     // the size check's upper bound (an APR zone fully refined)
  double bytes = 0.0;               // memory estimate for particles_bound
  double dt0 = 0.0;                 // the first step's timestep (every criterion, at t = 0)
  double dt_refinement = 1.0;       // 2^(-levels/dim) with a refining APR zone, else 1
  double t_end = 0.0;
  double expected_steps = 0.0;      // t_end / (dt0 dt_refinement)
  double expected_updates = 0.0;    // particles_bound x expected_steps
  double neighbours = 0.0;          // per particle: the kernel's support volume at h_fact on a lattice
  double expected_pairs = 0.0;      // expected_updates x neighbours: the cost of the run
};
// The fresh scene of `problem` with `params` (the run defaults resolved), configured as a run starts
// it and not yet initialised: for a caller that steps it itself (the MPI agreement tests).
template <int D>
void set_up_scene(const Problem& problem, ParamSet params, Simulation<D>& sim);
// Throws InputError as execute_run does (bad parameters, a run too large for the memory limit).
DryRun dry_run(const Problem& problem, ParamSet params, const RunOptions& opt);

// The snapshot a signal leaves in the run directory (removed once a resumed run has passed it).
constexpr const char* kInterruptedSnapshot = "interrupted.h5";
// "snap_0003.h5".
std::string snapshot_name(int index);

// A run stopped by SIGINT/SIGTERM after writing kInterruptedSnapshot; status "interrupted".
struct Interrupted : std::runtime_error {
  Interrupted(int sig, double t, long step, const std::string& snapshot);
  int signal;
};

// Returns the run's result (also written to out_dir/result.json; over several processes, by rank 0,
// whose result alone is complete). A run that becomes unstable
// returns status "failed" with the message, an interrupted one "interrupted" (and "signal");
// bad input, including a run too large for the memory limit, throws InputError before anything
// is written.
nlohmann::json execute_run(const Problem& problem, ParamSet params, const RunOptions& opt);

std::string build_commit();
// A fingerprint of the running executable (a hash of its bytes), "unknown" where it cannot be read.
std::string build_id();
std::string build_compiler();
std::string build_flags();

}  // namespace aprsph::verification
