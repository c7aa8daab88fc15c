// Apr<D>: adaptive particle refinement as a StepModule ("apr"), applying split then merge before
// every step and keeping the time series of ledgers.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "solver/apr/apr_update.hpp"
#include "solver/driver/simulation.hpp"

namespace aprsph {

template <int D>
class Apr : public StepModule<D> {
 public:
  // Validation runs at every update (cheap: a loop over the regions), so changes made through
  // config() are checked too.
  explicit Apr(AprConfig<D> cfg) : cfg_(std::move(cfg)) {}

  const char* name() const override { return "apr"; }

  // The tree is valid at this point (built at these positions, indices = particle indices) and
  // is read before any particle changes; the step rebuilds it after the drift. Children inherit
  // acc, dudt and alpha, so no extra derivative evaluation is needed.
  void before_step(Simulation<D>& sim) override {
    cfg_.kernel = sim.hydro.kernel;
    cfg_.defects = sim.defects;
    std::vector<int> active;
    if (active_particles) active = active_particles(sim);
    update(sim.particles, sim.box, sim.time, &sim.tree(), active_particles ? &active : nullptr);
  }

  // The plain interface: one update of `p`, recorded in the series.
  AprLedger update(ParticleSet<D>& p, const Box<D>& box, double time, const NeighbourTree<D>* tree = nullptr,
                   const std::vector<int>* active = nullptr) {
    const AprLedger l = apr_update(p, box, cfg_, time, tree, active);
    series_.add(l);
    return l;
  }

  // Individual-timestep hook: the indices APR may touch this step. Unset means all particles.
  std::function<std::vector<int>(const Simulation<D>&)> active_particles;

  AprConfig<D>& config() { return cfg_; }
  const AprConfig<D>& config() const { return cfg_; }
  const AprLedgerSeries& ledger() const { return series_; }
  void write_ledger_csv(const std::string& path) const { series_.write_csv(path); }

 private:
  AprConfig<D> cfg_;
  AprLedgerSeries series_;
};

}  // namespace aprsph
