// Run-time invariants of every run, checked every `invariants_every` steps and after the last:
// what the timestep limiter promises (audited by the solver right after each of its passes),
// neighbour completeness and the h-rho relation on a sample of particles against brute force,
// masses m0 / 2^level and unique IDs. Each violation is counted; the first of each kind is named
// (step, particle, what), and the run fails its problem if any occurred (verify.cpp).
#pragma once
#include <nlohmann/json.hpp>
#include <map>
#include <string>
#include <vector>

#include "solver/driver/simulation.hpp"
#include "verification/problem.hpp"

namespace aprsph::verification {

struct InvariantTally {
  long checked = 0;     // particles (or pairs' owners) examined
  long violations = 0;
  std::string first;    // "step S (t = T), particle ID: what", empty without a violation
};

struct InvariantSettings {
  long every = 10;     // steps between checks (1: every step)
  long sample = 256;   // particles per check for the brute-force comparisons and the limiter audit
};

inline InvariantSettings invariant_settings_from(const ParamSet& p) {
  return {p.integer("invariants_every"), p.integer("invariants_sample")};
}

template <int D>
class InvariantMonitor {
 public:
  // Turns on the solver's limiter audit and records the masses m 2^(level - default level) of the
  // initial particles (one value per base mass; every scene of the catalogue has one).
  InvariantMonitor(Simulation<D>& sim, const InvariantSettings& settings);

  // Called after every step (and once before the first, `steps` = 0): checks when due or `last`.
  void after_step(const Simulation<D>& sim, long steps, bool last);
  // Whether after_step(steps, last) checks now. Over several processes the run loop gathers the
  // particles for a check that is due; the processes that do not check mark the step passed.
  bool due(long steps, bool last) const {
    return settings_.every > 0 && steps != last_checked_ && (steps % settings_.every == 0 || last);
  }
  void passed(long steps) { last_checked_ = steps; }

  // {"every", "sample", per invariant {"checked", "violations", "first"}} and the metrics
  // invariant_checked_<name>, invariant_violations_<name> and invariant_violations (their total).
  nlohmann::json to_json() const;
  void add_metrics(Metrics& metrics) const;
  // Everything a resumed run needs to report what an uninterrupted one does: the tallies, the
  // last checked step, the base masses of the start and the solver's limiter audit, as numbers in
  // `state` ("invariants.*", "limiter_audit.*") and the first violation of each kind in `notes`.
  void save_state(const Simulation<D>& sim, std::map<std::string, double>& state,
                  std::map<std::string, std::string>& notes) const;
  // Throws InputError when the snapshot lacks them (written before the monitor saved its state).
  void restore_state(Simulation<D>& sim, const std::map<std::string, double>& state,
                     const std::map<std::string, std::string>& notes);
  // The tally of one invariant (empty when it was never checked).
  InvariantTally tally(const std::string& invariant) const {
    const auto it = tally_.find(invariant);
    return it == tally_.end() ? InvariantTally{} : it->second;
  }

 private:
  InvariantSettings settings_;
  std::vector<double> base_masses_;  // sorted distinct m 2^(level - default) at the start
  std::map<std::string, InvariantTally> tally_;
  long last_checked_ = -1;  // step of the last check (a step is checked once)

  void check_now(const Simulation<D>& sim, long steps);
  void check_neighbours_and_density(const Simulation<D>& sim, long steps);
  void check_masses(const Simulation<D>& sim, long steps);
  void check_ids(const Simulation<D>& sim, long steps);
  void record(const std::string& invariant, long steps, const Simulation<D>& sim, std::uint64_t id,
              const std::string& what);
};

extern template class InvariantMonitor<1>;
extern template class InvariantMonitor<2>;
extern template class InvariantMonitor<3>;

}  // namespace aprsph::verification
