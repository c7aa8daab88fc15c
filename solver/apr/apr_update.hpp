// apr_update: one adaptive-particle-refinement pass (split, then merge) on a particle set, usable
// without a Simulation; returns the ledger of what it did.
#pragma once
#include <vector>

#include "solver/apr/apr_config.hpp"
#include "solver/apr/apr_ledger.hpp"
#include "solver/neighbours/neighbour_tree.hpp"

namespace aprsph {

// Splits particles below their target level and merges pairs above it. `tree`, if given, must be
// built on the current positions with indices equal to particle indices (it is only read, before
// any particle changes). `active`, if given, restricts both to those particles (a hook for
// individual timesteps); null means all. `asleep`, if given (individual timesteps: 1 for a particle
// in mid-step), holds back every split or merge whose neighbourhood is not starting a step too (see
// apr_update.cpp); it needs `tree`. Tracking regions update their particle_id/centre in `cfg`
// (those that follow a point mass read `pm`).
// Enables the APR fields on first use, with every particle at cfg.default_level().
template <int D>
AprLedger apr_update(ParticleSet<D>& p, const Box<D>& box, AprConfig<D>& cfg, double time,
                     const NeighbourTree<D>* tree = nullptr, const std::vector<int>* active = nullptr,
                     const PointMassSet<D>* pm = nullptr, const std::vector<char>* asleep = nullptr,
                     long* waiting = nullptr);

// Particles per level, index = level, cfg.max_level + 1 entries.
template <int D>
std::vector<long> count_levels(const ParticleSet<D>& p, int max_level);

extern template AprLedger apr_update<1>(ParticleSet<1>&, const Box<1>&, AprConfig<1>&, double,
                                        const NeighbourTree<1>*, const std::vector<int>*,
                                        const PointMassSet<1>*, const std::vector<char>*, long*);
extern template AprLedger apr_update<2>(ParticleSet<2>&, const Box<2>&, AprConfig<2>&, double,
                                        const NeighbourTree<2>*, const std::vector<int>*,
                                        const PointMassSet<2>*, const std::vector<char>*, long*);
extern template AprLedger apr_update<3>(ParticleSet<3>&, const Box<3>&, AprConfig<3>&, double,
                                        const NeighbourTree<3>*, const std::vector<int>*,
                                        const PointMassSet<3>*, const std::vector<char>*, long*);

}  // namespace aprsph
