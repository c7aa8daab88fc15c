// A twin of a run: the same scene without its signal (e.g. the APR zone in gas at rest instead of
// gas carrying a wave), stepped alongside the run so that a measurement can subtract what the
// scene does by itself (the noise APR radiates from its splits, percent level, against a 1e-4
// wave) from what it does with the signal. For small perturbations the two responses superpose
// (linearised equations), so run minus twin is the signal's own response, to first order.
#pragma once
#include <algorithm>
#include <memory>

#include "solver/driver/simulation.hpp"

namespace aprsph::verification {

// An empty twin with the run's solver settings (hydro, defects, dt_max, integrator, box); the
// caller adds particles and modules, then calls initialise().
template <int D>
std::unique_ptr<Simulation<D>> make_twin(const Simulation<D>& sim) {
  auto t = std::make_unique<Simulation<D>>();
  t->hydro = sim.hydro;
  t->defects = sim.defects;
  t->dt_max = sim.dt_max;
  t->integrator = sim.integrator;
  t->gravity = sim.gravity;
  t->box = sim.box;
  return t;
}

template <int D>
class RestTwin : public StepModule<D> {
 public:
  // Without `lockstep` the twin takes its own steps and is only cut at the times it is asked for
  // (galilean_invariance: its timesteps are part of what is compared).
  explicit RestTwin(std::unique_ptr<Simulation<D>> twin, bool lockstep = true)
      : twin_(std::move(twin)), lockstep_(lockstep) {
    twin_->follow_dt_limit = lockstep;
  }
  const char* name() const override { return "rest_twin"; }
  // The twin is a whole simulation, not in the snapshot: a restart could not continue it.
  bool restartable() const override { return false; }
  // Lockstep: the twin first takes the run's last step exactly (follow_dt_limit: the run's own
  // bound on new APR children differs from the twin's in the last digits), then the run's next step
  // is capped at the twin's timestep, so the next gap suits the twin too. Both take the same steps (the
  // noise's time-stepping error, ~1% of it, would otherwise not cancel: it exceeds a 1e-4 wave).
  // Added after the Apr module, so the cap is the last word on the run's dt.
  void before_step(Simulation<D>& sim) override {
    at(sim.time);
    if (lockstep_) sim.dt_next = std::min(sim.dt_next, twin_->dt_next);
  }
  // The twin advanced to time t (its own timesteps, cut at t as the run loop cuts at its stops).
  // Const because measurements see the run as const: the twin is the run's companion state, owned
  // through a pointer, and only ever moves forward in time.
  const Simulation<D>& at(double t) const {
    const double eps = 1e-12 * std::max(1.0, std::abs(t));
    while (t - twin_->time > eps) {
      const double start = twin_->time;
      twin_->step(t - twin_->time);
      // A step that ends within 1e-7 of its length short of t lands on t: the two frames' steps
      // differ by the h-rho tolerance (~1e-10 of a step), and the sliver of a step after it
      // started another step sequence (galilean_invariance aprbox_d3_m1: 4e-3 apart by t = 0.5).
      if (std::abs(t - twin_->time) <= std::max(eps, 1e-7 * (twin_->time - start))) twin_->time = t;
    }
    return *twin_;
  }

 private:
  std::unique_ptr<Simulation<D>> twin_;
  bool lockstep_;
};

}  // namespace aprsph::verification
