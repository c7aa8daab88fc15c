// Domain<D>: this process's share of a domain decomposed over several processes (solver/mpi holds
// the MPI one). A Simulation without one owns every particle and pays nothing: each hook below is
// behind one null test. With one, the particle set holds the owned particles between steps and,
// from a tree build to the end of the force pass, also ghosts: copies of other processes'
// particles within reach of this share, which the density and force sums read but never update.
#pragma once
#include <cstddef>
#include <vector>

#include "solver/core/box.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

template <int D>
class Domain {
 public:
  virtual ~Domain() = default;
  // Before the tree is built: particles that left this share go to their new owners, arrivals are
  // appended, then ghosts are appended (copies of the particles of other shares whose kernel
  // support, or whose distance to this share, is within `support` times h of an owned particle,
  // with room for h to grow). `p` holds no ghosts on entry. `carried` (one entry per particle, e.g.
  // each particle's timestep criterion) travels with its particle and is resized like the set.
  virtual void exchange(ParticleSet<D>& p, const Box<D>& box, double support, std::vector<double>& carried) = 0;
  // The tree build's reorder: particle k is now the particle order[k] was.
  virtual void reordered(const std::vector<std::size_t>& order) = 0;
  // After the density pass and the switch: every ghost takes its owner's new values.
  virtual void refresh_ghosts(ParticleSet<D>& p) = 0;
  // After the density pass, on every process together. `failed`: the pass failed here (an h that
  // did not converge, as one does whose neighbours beyond the reach are missing). Returns
  // Reach::enough; Reach::redo if some owned particle's h grew past the reach its ghosts were
  // chosen for, or the pass failed somewhere, so the exchange must be redone with a longer reach;
  // Reach::given_up on every process once the reach has grown so far that a failure is the
  // physics's own (the caller throws on every process).
  enum class Reach { enough, redo, given_up };
  virtual Reach reach_exceeded(const ParticleSet<D>& p, bool failed) = 0;
  // 1 for each ghost, 0 for each owned particle, in the particle set's present order.
  virtual const std::vector<char>& ghost_mask() const = 0;
  // Forgets the ghosts (the caller removes them from the particle set with ghost_mask()).
  virtual void ghosts_dropped() = 0;
  // The smallest of x over every process (the global timestep).
  virtual double min_over_processes(double x) = 0;
  // Each entry summed over every process, the same bits on each (the gas's kicks on point masses).
  virtual void sum_over_processes(std::vector<double>& x) = 0;

  // What a run loop over the processes needs beyond the step (verification/runner/run_loop.cpp).
  // This process's rank among how many.
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Keeps this process's share of a set that every process holds whole, the same particles in
  // the same order (a scene every process set up, or a snapshot every process read).
  virtual void take_share(ParticleSet<D>& p, const Box<D>& box) = 0;
  // Every process's owned particles on rank 0, sorted by id; an empty set (with p's fields) on the
  // others. `p` holds no ghosts.
  virtual ParticleSet<D> gather(const ParticleSet<D>& p) const = 0;
  // Every process's x (all of one length) concatenated in rank order, on every process.
  virtual std::vector<double> gather_everywhere(const std::vector<double>& x) = 0;
};

}  // namespace aprsph
