// The first step module of a given type among a simulation's modules (the APR module, a probe, a
// twin), for measurements that read what a module kept; null when the run has none.
#pragma once
#include "solver/driver/simulation.hpp"

namespace aprsph::verification {

template <template <int> class M, int D>
const M<D>* find_module(const Simulation<D>& sim) {
  for (const auto& m : sim.modules())
    if (auto* a = dynamic_cast<const M<D>*>(m.get())) return a;
  return nullptr;
}

}  // namespace aprsph::verification
