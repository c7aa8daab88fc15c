// Timestep limiter for individual timesteps: no particle steps more than 2^max_diff bins longer
// than a neighbour (Saitoh & Makino 2009, ApJ 697, L99), and sleeping neighbours are woken when a
// short-stepping particle appears beside them, with the partial kick that keeps the KDK step
// consistent (Durier & Dalla Vecchia 2012, MNRAS 419, 465, sec. 3).
#pragma once
#include <algorithm>
#include <vector>

#include "solver/integrate/timestep_bins.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

// Particles per cell of the limiter's cached neighbour queries (as kCellSize for the hydro loops).
constexpr int kLimiterCellSize = 24;

// `bin` holds, for the particles starting a step now (`is_starting`), their tentative bins and, for
// the others, their current ones. One pass over `check` (some of the starting particles): deepens
// each to within max_diff of its deepest neighbour, and raises in `wake` (size n, -1 = none) the
// bin each sleeping neighbour must move to. Returns the checked particles whose bin changed.
// Pairs are those of the force sum (r < support max(h_i, h_j)); fixed particles neither limit nor
// are limited. Each particle's new bin depends only on the bins before the pass, so the result
// does not depend on the thread schedule.
template <int D>
std::vector<int> limit_bins(const ParticleSet<D>& p, const NeighbourTree<D>& tree, double support,
                            const std::vector<int>& check, const std::vector<char>& is_starting, int max_diff,
                            std::vector<int>& bin, std::vector<int>& wake) {
  const int n_check = static_cast<int>(check.size());
  std::vector<int> limited(p.size());
  if (wake.size() != p.size()) wake.assign(p.size(), -1);
  // By tree cell, as in the force loop: one walk per cell fills a cache of candidates, each
  // particle then selects its pairs from it (the same pairs as a per-particle query).
  std::vector<int> cell_nodes, offsets, members;
  tree.group_by_cell(check, kLimiterCellSize, cell_nodes, offsets, members);
  const int n_groups = static_cast<int>(cell_nodes.size());
  const double half_lmin = 0.5 * tree.box().min_periodic_length();
#pragma omp parallel if (n_check > 4000)
  {
    std::vector<Neighbour<D>> nb;
    std::vector<int> js, sel;
    CellCache<D> cache;
    auto limit_one = [&](int i, const CellCache<D>* cc) {
      int b = bin[i];
      if (!p.fixed[i]) {
        js.clear();
        if (cc) {
          cache.select_symmetric(p.pos[i], p.h[i], support, sel);
          for (int k : sel) js.push_back(cache.j[k]);
        } else {
          tree.symmetric(p.pos[i], p.h[i], support, nb);
          for (const auto& n : nb) js.push_back(n.j);
        }
        for (int j : js)
          if (!p.fixed[j]) b = std::max(b, bin[j] - max_diff);
        for (int j : js) {
          if (p.fixed[j] || is_starting[j] || bin[j] >= b - max_diff) continue;
#pragma omp critical(aprsph_wake)
          wake[j] = std::max(wake[j], b - max_diff);
        }
      }
      limited[i] = b;
    };
#pragma omp for schedule(dynamic, 1)
    for (int g = 0; g < n_groups; ++g) {
      const int b = offsets[g], e = offsets[g + 1];
      Vec<D> lo, hi;
      double hq;
      cell_extent(p.pos, p.h, members, b, e, lo, hi, hq);
      // A radius beyond half a periodic length could see two images of one particle.
      const bool cached = support * std::max(hq, tree.hmax()) < half_lmin;
      if (cached) tree.collect_symmetric(lo, hi, hq, support, cache);
      for (int a = b; a < e; ++a) limit_one(members[a], cached ? &cache : nullptr);
    }
  }
  std::vector<int> changed;
  for (int i : check) {
    if (bin[i] != limited[i]) changed.push_back(i);
    bin[i] = limited[i];
  }
  return changed;
}

// limit_bins until no starting bin changes, so a deep bin propagates through the starters at once
// (sleepers follow at their next sync point; Saitoh & Makino 2009). The first pass checks every
// starting particle; later passes only the starting neighbours of those that just changed (the
// pair criterion is symmetric, so a query around each changed particle finds them): the same
// fixed point as repeating full passes, for the cost of one. Returns the passes that changed a bin.
template <int D>
int limit_bins_to_fixpoint(const ParticleSet<D>& p, const NeighbourTree<D>& tree, double support,
                           const std::vector<int>& starting, const std::vector<char>& is_starting, int max_diff,
                           std::vector<int>& bin, std::vector<int>& wake) {
  std::vector<int> check = starting;
  std::vector<char> queued(p.size(), 0);
  std::vector<Neighbour<D>> nb;
  int passes = 0;
  for (int pass = 0; pass < bins::kMaxBin && !check.empty(); ++pass) {
    const std::vector<int> changed = limit_bins(p, tree, support, check, is_starting, max_diff, bin, wake);
    if (changed.empty()) break;
    ++passes;
    check.clear();
    for (int c : changed) {
      tree.symmetric(p.pos[c], p.h[c], support, nb);
      for (const auto& n : nb)
        if (is_starting[n.j] && !queued[n.j]) {
          queued[n.j] = 1;
          check.push_back(n.j);
        }
    }
    std::sort(check.begin(), check.end());
    for (int c : check) queued[c] = 0;
  }
  return passes;
}

// What the limiter promises, audited right after it ran (Simulation::audit_limiter): for each
// particle starting a step, every neighbour that starts too lies within max_diff bins of it, and
// every sleeping neighbour at most max_diff bins shallower (it was woken if it had to be). A
// sleeper may be deeper: only one woken in this very pass by another particle can be, and this one
// follows it at its next start (Saitoh & Makino 2009 propagate a deep bin one hop per step).
// Pairs are the force's (r < support max(h_i, h_j)); fixed particles are exempt.
struct LimiterAudit {
  long checked = 0;     // starting particles whose neighbourhood was audited
  long violations = 0;  // pairs outside the stated bin difference
  long first_step = -1;
  std::uint64_t first_id = 0, first_neighbour = 0;
  int first_gap = 0;    // bin_i - bin_j of the first violating pair
};

// Audits at most `sample` of the starting particles (evenly strided, so the same ones for any
// thread count) against `bin`, the bins after the limiter and its wake-ups.
template <int D>
void audit_limiter_bins(const ParticleSet<D>& p, const NeighbourTree<D>& tree, double support,
                   const std::vector<int>& starting, const std::vector<char>& is_starting,
                   const std::vector<std::int8_t>& bin, int max_diff, std::size_t sample, long step,
                   LimiterAudit& audit) {
  if (starting.empty() || sample == 0) return;
  const std::size_t stride = std::max<std::size_t>(1, (starting.size() + sample - 1) / sample);
  std::vector<Neighbour<D>> nb;
  for (std::size_t a = 0; a < starting.size(); a += stride) {
    const int i = starting[a];
    if (p.fixed[i]) continue;
    ++audit.checked;
    tree.symmetric(p.pos[i], p.h[i], support, nb);
    for (const auto& n : nb) {
      if (p.fixed[n.j]) continue;
      const int gap = bin[i] - bin[n.j];
      if (gap <= max_diff && (!is_starting[n.j] || gap >= -max_diff)) continue;
      if (audit.violations++ == 0) {
        audit.first_step = step;
        audit.first_id = p.id[i];
        audit.first_neighbour = p.id[n.j];
        audit.first_gap = gap;
      }
    }
  }
}

// Moves sleeping particle j, mid-step at tick `now`, to the shorter bin `new_bin`: its step now
// ends at the first sync point of that bin after `now`, and its opening half kick and the drift
// since the step began are corrected as if it had started with that length. Returns the change
// of the opening half kick's length in time (negative), so a caller can mirror it.
template <int D>
double wake_particle(ParticleSet<D>& p, TimestepState& st, int j, int new_bin, Tick now, double tick,
                   bool evolve_u) {
  const Tick period = bins::ticks_of(new_bin);
  const Tick end_new = (now / period + 1) * period;
  const Tick len_new = std::min(end_new - st.t_begin[j], st.length[j]);
  const double dkick = 0.5 * static_cast<double>(len_new - st.length[j]) * tick;
  const Vec<D> dv = dkick * p.acc[j];
  p.vel[j] += dv;
  p.pos[j] += static_cast<double>(now - st.t_begin[j]) * tick * dv;
  if (evolve_u) p.u[j] += dkick * p.dudt[j];
  st.length[j] = len_new;
  st.bin[j] = static_cast<std::int8_t>(new_bin);
  return dkick;
}

}  // namespace aprsph
