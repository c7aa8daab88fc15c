// Apr<D>: adaptive particle refinement as a StepModule ("apr"), applying split then merge before
// every step and keeping the time series of ledgers.
#pragma once
#include <map>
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
  // acc, dudt and alpha, so global steps need no extra derivative evaluation (individual ones
  // evaluate them again around the new particles: Simulation::refresh_around).
  // With individual timesteps only the particles starting a step now are split or merged, and
  // only where their neighbours start one too (counted in timers.counts["apr_waits"] otherwise).
  void before_step(Simulation<D>& sim) override {
    cfg_.kernel = sim.hydro.kernel;
    cfg_.defects = sim.defects;
    const PointMassSet<D>* pm = sim.point_masses.empty() ? nullptr : &sim.point_masses;
    if (!sim.integrator.individual_timesteps) {
      update(sim.particles, sim.box, sim.time, &sim.tree(), nullptr, pm);
      return;
    }
    const std::vector<int> active = sim.synchronised_particles();
    std::vector<char> asleep(sim.particles.size(), 1);
    for (const int i : active) asleep[i] = 0;
    const AprLedger l = apr_update(sim.particles, sim.box, cfg_, sim.time, &sim.tree(), &active, pm, &asleep,
                                   &sim.timers.counts["apr_waits"]);
    series_.add(l);
  }

  // apr_ledger.csv: one row per update, with a column per level the configuration can reach.
  std::vector<SeriesFile> series_files() const override {
    return {{"apr_ledger.csv", AprLedgerSeries::csv_header(ledger_levels())}};
  }
  void take_series_rows(std::map<std::string, std::vector<std::string>>& rows) override {
    auto& out = rows["apr_ledger.csv"];
    const auto& entries = series_.entries();
    for (; emitted_ < entries.size(); ++emitted_) out.push_back(AprLedgerSeries::csv_row(entries[emitted_], ledger_levels()));
  }

  // The plain interface: one update of `p`, recorded in the series.
  AprLedger update(ParticleSet<D>& p, const Box<D>& box, double time, const NeighbourTree<D>* tree = nullptr,
                   const std::vector<int>* active = nullptr, const PointMassSet<D>* pm = nullptr) {
    const AprLedger l = apr_update(p, box, cfg_, time, tree, active, pm);
    series_.add(l);
    return l;
  }

  AprConfig<D>& config() { return cfg_; }
  const AprConfig<D>& config() const { return cfg_; }
  const AprLedgerSeries& ledger() const { return series_; }
  // Level columns of the ledger's CSV rows (every level the configuration can reach).
  std::size_t ledger_levels() const { return static_cast<std::size_t>(cfg_.max_level) + 1; }
  void save_state(std::map<std::string, double>& state) const override { series_.save_state(state, "apr."); }
  void load_state(const std::map<std::string, double>& state) override { series_.restore_state(state, "apr."); }

 private:
  AprConfig<D> cfg_;
  AprLedgerSeries series_;
  std::size_t emitted_ = 0;  // ledger entries already handed out as CSV rows
};

}  // namespace aprsph
