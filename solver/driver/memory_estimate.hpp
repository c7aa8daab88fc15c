// Bytes a Simulation<D> holds per particle, from the field list and the solver's own per-particle
// arrays, for the size check before a run starts. Each term names the arrays it counts; the
// estimate is meant as an upper bound of the peak (compared with measured peaks in bench/).
#pragma once
#include <cstddef>
#include <type_traits>
#include <vector>

#include "solver/integrate/timestep_bins.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

// `modules`: the optional field modules the run enables (Module::apr, number_density, gravity,
// local_eos, viscosity).
template <int D>
double bytes_per_particle(const std::vector<Module>& modules) {
  ParticleSet<D> p;
  for (const Module m : modules) p.enable(m);
  const bool apr = p.enabled(Module::apr);
  double fields = 0.0;
  p.for_each_field([&](const FieldInfo&, const auto& v) {
    fields += sizeof(typename std::decay_t<decltype(v)>::value_type);
  });
  constexpr double kD = sizeof(double), kI = sizeof(int);
  // Set-up appends particle by particle, so each field's capacity can reach twice its size; a
  // reorder copies one field at a time.
  const double storage = 2.0 * fields + sizeof(Vec<D>);
  // Simulation: predicted velocities and energies, the previous divergence (and nu of the
  // physical viscosity).
  const double driver = sizeof(Vec<D>) + 2 * kD + (p.enabled(Module::viscosity) ? kD : 0.0);
  // TimestepState (bin, t_begin, length, dt_wanted, rho_last, h_last), and its copy in a remap;
  // global steps keep only bin and dt_wanted, so for them this bounds the term from above.
  const double steps = 2.0 * (1 + 2 * sizeof(Tick) + 3 * kD);
  // Tree: permutation, slot, positions, h, and about 2 n / leaf size nodes.
  using Tree = NeighbourTree<D>;
  const double tree = sizeof(std::size_t) + kI + sizeof(Vec<D>) + kD +
                      2.0 * sizeof(typename Tree::Node) / Tree::kLeafSize;
  // Force pass (its workspace's seven per-particle arrays), cell grouping (four int arrays),
  // snapshot buffer (N x 3).
  const double passes = 7 * kD + 4 * kI + 3 * kD;
  // APR with individual timesteps: the id -> index map of a remap (node, key, value, bucket).
  const double apr_map = apr ? 4 * sizeof(void*) + 2 * sizeof(std::uint64_t) : 0.0;
  return storage + driver + steps + tree + passes + apr_map;
}

// Memory of the process besides the particles (code, HDF5, OpenMP stacks), a measured base.
constexpr double kBaseBytes = 64.0 * 1024 * 1024;

}  // namespace aprsph
