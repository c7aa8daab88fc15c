// Simulation<D>: particles, domain and settings, and one kick-drift-kick step as a readable list of
// stages, each timed: either one global timestep, or a block of individual power-of-two timesteps
// (Price et al. 2018, PASA 35, e031, sec. 2.3.2). Point masses are state beside the gas and step in
// the same kick-drift-kick; optional physics acting between steps (APR, accretion) plugs in as
// StepModules. A scene without point masses, physical viscosity or a locally isothermal gas
// allocates none of their fields and enters none of their loops.
#pragma once
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/core/box.hpp"
#include "solver/driver/conserved.hpp"
#include "solver/driver/domain.hpp"
#include "solver/hydro/forces.hpp"
#include "solver/hydro/hydro_config.hpp"
#include "solver/integrate/timestep_bins.hpp"
#include "solver/integrate/timestep_limiter.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"
#include "solver/particles/point_mass_set.hpp"
#include "solver/physics/point_mass_gravity.hpp"

namespace aprsph {

template <int D>
class Simulation;

// One time series a step module writes: its file name in the run directory and its CSV header.
struct SeriesFile {
  std::string name;
  std::string header;
};

// A piece of optional physics acting between steps (adaptive particle refinement, accretion).
// Absent modules cost nothing: the step loops over an empty list.
template <int D>
class StepModule {
 public:
  virtual ~StepModule() = default;
  virtual const char* name() const = 0;
  // Called at the start of each step, before the first kick, on synchronised particles. With
  // individual timesteps it is called at every substep; Simulation::synchronised_particles()
  // lists the particles starting a step then (all of them at the start of a block). A module may
  // add or remove gas particles (new ids start a step at once) and change the point masses.
  virtual void before_step(Simulation<D>& sim) = 0;
  // The module's time series (apr_ledger.csv, accretion.csv): file names and headers, then after
  // each step the rows made since the last call, by file name. The run appends them as it goes
  // (solver/io/time_series), so a killed run keeps them and a resumed one continues them.
  virtual std::vector<SeriesFile> series_files() const { return {}; }
  virtual void take_series_rows(std::map<std::string, std::vector<std::string>>& rows) {}
  // Scalars a restart needs beyond the particles (the accretion energy sink term, a probe's peaks,
  // the APR ledger's running totals), kept in the snapshot's /aprsph/ModuleState under
  // "<name>.<key>"; a module that finds none of its keys keeps its fresh state.
  virtual void save_state(std::map<std::string, double>& state) const {}
  virtual void load_state(const std::map<std::string, double>& state) {}
  // Energy the module has taken out of kinetic + thermal + gravitational so far (a sink term of
  // the energy ledger, e.g. accretion); 0 for a module that conserves energy.
  virtual double energy_removed() const { return 0.0; }
  // False for a module whose state a snapshot cannot hold (a whole twin simulation): a run with
  // it cannot continue bit-identically from a snapshot, so resuming it is refused.
  virtual bool restartable() const { return true; }
  // True for a module that only reads the state (a probe measuring during the run): a run over
  // several processes runs it on rank 0, on every particle gathered there before each step.
  virtual bool observer() const { return false; }
  // True for a module that acts on every process's share when the simulation has a domain
  // (accretion: each process tests its own gas, and every process applies every event to the
  // point masses it holds). A run over several processes refuses the modules that are neither.
  virtual bool distributed() const { return false; }
};

struct StepTimers {
  std::map<std::string, double> seconds;  // stage name -> accumulated wall seconds
  std::map<std::string, long> counts;     // e.g. density iterations, neighbours, pairs
};

template <int D>
class Simulation {
 public:
  ParticleSet<D> particles;
  PointMassSet<D> point_masses;  // empty: no gravity
  GravityConfig gravity;
  Box<D> box;
  HydroConfig hydro;
  InjectedDefects defects;  // test-only hook; all off by default
  double time = 0.0;
  long step_count = 0;
  double dt_next = 0.0;     // shortest timestep chosen at the last force evaluation
  double dt_max = INFINITY;
  long particle_updates = 0;
  StepTimers timers;
  IntegratorConfig integrator;  // global (default) or individual timesteps, and the limiter
  // Global steps only: take exactly the step's dt_limit, whatever the criteria say. For a twin run
  // kept in lockstep with another whose steps already respect both runs' criteria.
  bool follow_dt_limit = false;
  // Individual timesteps: audit what the limiter promises after each of its passes, on at most
  // this many starting particles per substep (0: off), into limiter_audit (run-time invariants).
  std::size_t audit_limiter = 0;
  LimiterAudit limiter_audit;

  // With individual timesteps, one record per substep (when record_substeps is set): how many
  // particles were active and the substep's wall time (for the substep-cost benchmark).
  struct SubstepRecord {
    long active;
    double seconds;
    std::map<std::string, double> stages;  // the substep's share of timers.seconds
  };
  bool record_substeps = false;
  std::vector<SubstepRecord> substep_log;

  Simulation() = default;

  void add_module(std::unique_ptr<StepModule<D>> m) { modules_.push_back(std::move(m)); }
  const std::vector<std::unique_ptr<StepModule<D>>>& modules() const { return modules_; }
  // Hands every module over (a run over several processes keeps the observers apart).
  std::vector<std::unique_ptr<StepModule<D>>> take_modules() {
    std::vector<std::unique_ptr<StepModule<D>>> m = std::move(modules_);
    modules_.clear();
    return m;
  }

  // Density, switch and forces at the initial state; sets dt_next. Call once before stepping
  // (a restart from a snapshot that stores acc, dudt and alpha skips it).
  void initialise();

  // Adds a point mass (its id from the gas allocator, so ids are unique across both sets).
  std::size_t add_point_mass(const PointMassSpec<D>& s);
  // The timestep criterion of the point masses' own orbits at the last evaluation.
  double point_mass_timestep() const { return dt_pm_; }
  // Accretion of gas particle i by point mass k, called before i is removed: the non-gravitational
  // force on i (m_i (acc_i - acc_ext_i), the reaction of its pairs, which its neighbours' coming
  // opening kicks still contain) goes to k for the opening half kick i would have taken, so the
  // exchange stays exact with global steps (Phantom likewise hands the sink the accreted force).
  void inherit_accreted_force(std::size_t k, int i);

  // One step of at most dt_limit; returns its length. Global timesteps: one kick-drift-kick step.
  // Individual timesteps: one block, i.e. every substep until all particles are synchronised
  // again, so measurements, snapshots and conservation sums always see synchronised particles.
  double step(double dt_limit = INFINITY);

  // Individual timesteps: indices of the particles starting a step at the current substep.
  std::vector<int> synchronised_particles() const;
  // Per-particle bins and step ticks (individual timesteps), indexed like the particles.
  const TimestepState& timestep_state() const { return ts_; }
  // Restart with individual timesteps: the per-particle state the next block depends on beyond
  // the particle fields (each criterion dt, which sets the block length and the bins, and the
  // last block's bins, which place new APR particles), as written in the snapshot. Without it a
  // restart would recompute the criteria from the kicked velocities and differ in the last bits.
  void restore_timestep_state(std::vector<double> dt_wanted, std::vector<std::int8_t> bin);
  // Particles per bin (index = bin) and the deepest bin in use.
  std::vector<long> bin_counts() const;

  // Rebuilds the tree in spatial order and recomputes density, forces and the timestep at the
  // current state without moving particles (used after particles are added or removed).
  void refresh_derivatives();

  // After reading a restart snapshot: build the tree over the stored order without reordering, so
  // the run continues with exactly the sums it would have had.
  void prepare_restart();

  const NeighbourTree<D>& tree() const { return tree_; }
  // Rebuilds the tree and reorders particles along it (kd-tree order: spatially coherent).
  void rebuild_tree();

  std::vector<int> all_indices() const;

  // Decomposed over processes (solver/mpi): this process's share. Null, the default: every
  // particle is owned and no hook runs. Global steps of hydrodynamics with point masses (held by
  // every process; the gas's kicks on live ones summed over the processes), physical viscosity
  // and distributed modules (accretion) for now: initialise() and prepare_restart() refuse a
  // domain with other step modules or individual timesteps.
  std::shared_ptr<Domain<D>> domain;

 private:
  NeighbourTree<D> tree_;
  std::vector<std::unique_ptr<StepModule<D>>> modules_;
  std::vector<Vec<D>> vel_pred_;
  std::vector<double> u_pred_;
  std::vector<double> divv_old_;
  std::vector<double> nu_;  // physical viscosity: each particle's nu at the current force evaluation
  ForceWorkspace<D> force_ws_;  // the force pass's per-particle terms, kept between passes
  double dt_pm_ = INFINITY;  // point masses' own criterion (point_mass_accelerations)
  // Forces inherited from accreted particles, applied to the point masses with the next opening
  // half kick: forces with global steps, impulses (times the half step) otherwise.
  std::vector<Vec<D>> pm_inherited_;
  std::vector<Vec3> pm_inherited_moment_;
  std::vector<Vec<D>> pm_wake_shift_;  // the point masses' share of wake-up drift corrections
  std::map<Tick, std::vector<Vec<D>>> pm_history_;  // point-mass positions at this block's sync points
  TimestepState ts_;       // per-particle bins (kept in particle order through every reorder)
  // ts_ sized to the particles, with the arrays this integrator needs (TimestepState::individual).
  void resize_timestep_state() {
    ts_.individual = integrator.individual_timesteps;
    ts_.resize(particles.size());
  }
  Tick tick_now_ = 0;      // position within the current block
  double tick_ = 0.0;      // seconds per tick in the current block
  double block_t0_ = 0.0;  // time at the start of the current block
  double moved_since_build_ = 0.0;  // bound on any particle's displacement since the last build
  double h_min_block_ = 0.0;        // smallest h at the start of the current block
  // A mid-block substep rebuilds a loosened tree only with at least 1/kRebuildShare active.
  static constexpr std::size_t kRebuildShare = 8;

  void derivatives(double dt_switch);
  // The predicted velocities and energies at the force evaluation (global steps and the first
  // evaluation), pred_half_dt_ past the kicked state (Price et al. 2018, eqs. 77-78).
  void predict_all(double half_dt);
  double pred_half_dt_ = 0.0;
  // With a domain: the indices of the owned particles (every particle without ghosts); the
  // ghosts' removal after the force pass.
  std::vector<int> owned_indices() const;
  void drop_ghosts();
  // Stages shared by a global and an active-set evaluation: locally isothermal sound speeds
  // before the density pass, the physical viscosity's velocity gradients and nu between density
  // and forces, point-mass gravity after the force pass (returns the gas's orbital criterion).
  void local_sound_speeds();
  // The sound speeds, then h, rho, Omega and div v of `active`, counted in the timers.
  void density_stage(const std::vector<int>& active);
  void viscosity_stage(const std::vector<int>& active);
  double gravity_stage(const std::vector<int>& active);
  bool has_mobile_point_masses() const { return !point_masses.empty() && point_masses.any_mobile(); }
  void advance_point_masses(double dt);
  void kick_inherited(double half);
  void mirror_wake(int j, double dkick, double elapsed, const Vec<D>& x_before);
  double global_step(double dt_limit);
  double block_step(double dt_limit);
  void substep(double block);
  // Substep stages (individual timesteps).
  bool apply_modules();
  std::vector<int> fresh_;  // the particles the last apply_modules added (APR children, merged ones)
  double fresh_timestep(int i) const;
  void refresh_around(const std::vector<int>& fresh);
  std::vector<int> indices_of(std::vector<ParticleId> ids) const;  // ascending indices of those ids
  void choose_bins(double block, bool fresh_particles);
  // Half a kick over each listed particle's own step: opens a step (starting) and closes one (active).
  void half_kick(const std::vector<int>& which);
  Tick next_sync_tick() const;
  std::vector<int> drift_to_next_sync(Tick next);
  void predict();
  void active_derivatives(const std::vector<int>& active);
  template <class F>
  void timed(const char* stage, F&& f);
};

extern template class Simulation<1>;
extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace aprsph
