// The APR ledger's totals as metrics, relative to the gas's totals now: what splits and merges
// changed in mass, momentum (per sum m c) and kinetic + thermal energy, per event and at worst in a
// single update, and whether splits - merges accounts for the change in particle count exactly.
#pragma once
#include <cmath>

#include "solver/apr/apr.hpp"
#include "verification/problem.hpp"
#include "verification/setup/find_module.hpp"

namespace aprsph::verification {

// Adds the ledger metrics of the run's Apr module (none without one); c is the momentum scale's
// speed, n0 the particle count at the start.
template <int D>
void add_apr_ledger_metrics(const Simulation<D>& sim, double c, double n0, Metrics& r) {
  const Apr<D>* apr = find_module<Apr>(sim);
  if (!apr) return;
  const auto& p = sim.particles;
  const AprLedger& t = apr->ledger().totals();
  double mass = 0.0, e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    mass += p.mass[i];
    e += p.mass[i] * (0.5 * p.vel[i].squaredNorm() + p.u[i]);
  }
  double dp = 0.0;
  for (double v : t.d_momentum) dp += v * v;
  r["apr_splits"] = static_cast<double>(t.splits);
  r["apr_merges"] = static_cast<double>(t.merges);
  r["ledger_mass"] = std::abs(t.d_mass) / mass;
  r["ledger_momentum"] = std::sqrt(dp) / (mass * c);
  r["ledger_energy"] = std::abs(t.d_energy()) / e;
  const double events = std::max(1.0, static_cast<double>(t.splits + t.merges));
  r["ledger_energy_per_event"] = r["ledger_energy"] / events;
  r["ledger_energy_max_update"] = apr->ledger().max_abs_d_energy() / e;
  r["ledger_count_error"] = std::abs(static_cast<double>(p.size()) - n0 - (t.splits - t.merges));
}

}  // namespace aprsph::verification
