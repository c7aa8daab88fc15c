// The APR update (split then merge, with the ledger), instantiated for 1, 2 and 3 dimensions.
#include "solver/apr/apr_update.hpp"

#include "solver/apr/apr_merge.hpp"
#include "solver/apr/apr_relax.hpp"
#include "solver/apr/apr_split.hpp"

#include <algorithm>
#include <cmath>

namespace aprsph {

template <int D>
std::vector<long> count_levels(const ParticleSet<D>& p, int max_level) {
  std::vector<long> n(static_cast<std::size_t>(max_level) + 1, 0);
  if (!p.apr_enabled()) {
    n[0] = static_cast<long>(p.size());
    return n;
  }
  for (const auto l : p.level) n[std::clamp<int>(l, 0, max_level)] += 1;
  return n;
}

// The h ramp (AprConfig::h_ramp): a fine particle at depth t w inside its zone boundary (t in
// [0, 1], w = h_ramp h 2^(1/d)) takes h_scale = (1 + S(t)) (1 + (b^d - 1) S(t)), S the smoothstep
// from 1 at the boundary to 0 at t = 1 and b = h_boost, so at the boundary the h constraint sees
// twice its mass (the next coarser level's h) times the boost, and deeper in its own. A coarser
// particle within w outside a finer zone takes 1 + (b^d - 1) S(t), so h is continuous across the
// boundary and every particle near it samples the coarse lattice with b times the usual number of
// smoothing lengths (the quadrature error of a lattice whose spacing halves at a plane is
// ~(dx/h)^2 / 32 |h^2 W'|, 1.6% at h = dx for the quintic, in 1D). Depths come from bisection
// on the zone test with the boundaries moved. w uses the particle's unscaled h
// (h / h_scale^(1/d)): with the scaled h, s raised h, which widened the ramp, which raised s again,
// and a Sod shock entering the ramp kicked the kinetic energy by 0.9% in one step.
// `only`, if given, limits the update to those particles.
template <int D>
void set_h_scale(ParticleSet<D>& p, const AprZones<D>& zones, const AprConfig<D>& cfg,
                 const std::vector<std::size_t>* only = nullptr) {
  if (!(cfg.h_ramp > 0.0)) return;
  const double boost = std::pow(cfg.h_boost, D) - 1.0;
  // Boundary k separates target levels k - 1 and k; only those some region can make are walked.
  int deepest = 0;
  double shell = INFINITY;  // the narrowest shell of nested zones
  for (const auto& r : cfg.regions) {
    deepest = std::max(deepest, r.levels);
    if (r.levels > 1) shell = std::min(shell, r.shell_width);
  }
  if (deepest > 1 && cfg.defects.apr_nested_ramp_off) return;  // test-only defect
  const int k_lo = cfg.mode == AprMode::refine ? 1 : std::max(1, cfg.max_level - deepest + 1);
  const int k_hi = cfg.mode == AprMode::refine ? std::min(cfg.max_level, deepest) : cfg.max_level;
  auto smooth = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return 1.0 - t * t * (3.0 - 2.0 * t);
  };
  // Distance in [0, w] over which the boundaries must move (sign -1: towards the fine side, +1:
  // towards the coarse side) before the target level crosses `level`; `inside` is the test.
  // Bisected to round-off: a coarser depth (12 halvings, w/4096) is a step function of position
  // whose steps round-off crosses at random, which moved h by 1e-4 between the unit-scale and the
  // 1e-10-scaled gas box (scale_invariance). Only particles in the ramp bands get here.
  auto depth = [&](const Vec<D>& x, double w, double sign, auto inside) {
    double lo = 0.0, hi = w;
    const int halvings = cfg.defects.ramp_depth_coarse ? 12 : 64;
    for (int it = 0; it < halvings && hi - lo > 4e-16 * w; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(zones.target(x, sign * mid)) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // Nested shells: the scale is a product over the boundaries, s = prod_k 2 g_k over the
  // boundaries the particle lies inside and prod_k g_k over the rest, each g_k one boundary's ramp
  // relative to its coarse side's mass (1/2 deep inside, 1 far outside). So s m, and with it h, is
  // continuous across every boundary however the ramps overlap; with one boundary it is the
  // formula above.
  auto one = [&](std::size_t i) {
    const int level = p.level[i];
    const double h_own = unscaled_h(p, static_cast<int>(i));
    double s = 1.0;
    for (int k = k_lo; k <= k_hi; ++k) {
      // Both sides of boundary k ramp over h_ramp smoothing lengths of level k - 1.
      double w = cfg.h_ramp * h_own * std::pow(2.0, static_cast<double>(level - k + 1) / D);
      if (k < k_hi) w = std::min(w, shell);  // the ramp ends where the next finer shell begins
      if (level >= k) {  // the fine side of boundary k
        if (zones.target(p.pos[i], -w) < k) {  // within w inside the boundary (or outside it)
          const double d = zones.target(p.pos[i]) < k
                               ? 0.0
                               : depth(p.pos[i], w, -1.0, [k](int target) { return target >= k; });
          const double sm = smooth(d / w);
          s *= (1.0 + sm) * (1.0 + boost * sm);
        }
      } else if (boost != 0.0 && zones.target(p.pos[i], w) >= k && zones.target(p.pos[i]) < k) {
        const double d = depth(p.pos[i], w, 1.0, [k](int target) { return target < k; });
        s *= 1.0 + boost * smooth(d / w);
      }
    }
    // h follows the scale (h = h_fact (s m / rho)^(1/D)), so unscaled_h stays the particle's own
    // until the next density solve: the merge reads it right after the children's early update.
    if (p.h_scale[i] > 0.0) p.h[i] *= std::pow(s / p.h_scale[i], 1.0 / D);
    p.h_scale[i] = s;
  };
  if (only) {
    for (const std::size_t i : *only) one(i);
    return;
  }
  // Every particle (a sleeping one's scale is read at its next density solve): the merge has
  // renumbered the particles, so the active list no longer applies. A sleeper's predicted h keeps
  // the scale of its last solve, so the next update reads its unscaled h against the moved scale
  // and s flickers: with uncapped ramps through three nested shells (s up to 8) the limiter's bins
  // broke and the energy grew by 10%; with each ramp ending at the next shell (s <= 2) keeping the
  // sleepers' scales until they start a step measured the same (1D static box 3.72 against 3.70%,
  // 2D Mach-2 sweep 45.6 against 44.9%).
  for (std::size_t i = 0; i < p.size(); ++i) one(i);
}

// With individual timesteps a split or merge replaces particles that sleeping neighbours took
// their opening kick from: such a neighbour closes its step on forces from the children, while
// the parent's side of the pair saw it before and the children after, so the pair's impulses
// differ at first order in dt. A particle that would split or merge therefore waits, left out of
// `active`, until every particle it interacts with is starting a step as well; then
// Simulation::refresh_around evaluates the forces around the new particles again and both sides of
// every pair the event touched open their steps on them. Waiting for the second ring too (the
// pairs of the densities the event changes) kept 3D momentum 6x better in blast_through_zone but
// delayed splits enough to raise the blips (entering shock 9.8 -> 11.1% of rho0, rms in the
// Keplerian disc zone 4.3 -> 5.9%; with the first ring only 10.4% and 4.6%). The limiter keeps
// neighbouring steps within its factor, so a wait lasts at most the longest neighbouring step.
// Returns the number held back.
template <int D>
long hold_back_unsynchronised(const ParticleSet<D>& p, const AprZones<D>& zones, const AprConfig<D>& cfg,
                              const NeighbourTree<D>& tree, const std::vector<char>& asleep,
                              std::vector<int>& active) {
  const double support = kernels::support_radius(cfg.kernel);
  std::vector<Neighbour<D>> nb;
  long held = 0;
  std::vector<int> kept;
  kept.reserve(active.size());
  for (const int i : active) {
    const int target = zones.target(p.pos[i]);
    const bool changes = !p.fixed[i] && (p.level[i] < std::min(target, cfg.max_level) || p.level[i] > target);
    bool wait = false;
    if (changes) {
      tree.symmetric(p.pos[i], p.h[i], support, nb);
      for (const auto& n : nb) wait = wait || asleep[n.j] != 0;
    }
    if (wait) ++held;
    else kept.push_back(i);
  }
  active.swap(kept);
  return held;
}

template <int D>
AprLedger apr_update(ParticleSet<D>& p, const Box<D>& box, AprConfig<D>& cfg, double time,
                     const NeighbourTree<D>* tree, const std::vector<int>* active_in, const PointMassSet<D>* pm,
                     const std::vector<char>* asleep, long* waiting) {
  cfg.validate();
  if (!p.apr_enabled()) {
    p.enable_apr();
    std::fill(p.level.begin(), p.level.end(), static_cast<std::int8_t>(cfg.default_level()));
  }
  std::vector<Vec<D>> centres;
  for (auto& r : cfg.regions) {
    const bool frozen = cfg.defects.apr_zone_frozen &&
                        (r.kind == RegionKind::point_mass_com || r.kind == RegionKind::track_point_mass);  // test-only defect
    centres.push_back(frozen ? r.centre : r.update_centre(p, box, time, pm));
  }
  const AprZones<D> zones(cfg, box, std::move(centres));
  std::vector<int> synchronised;
  const std::vector<int>* active = active_in;
  if (active_in && asleep && tree && !cfg.defects.apr_unsynchronised) {
    synchronised = *active_in;
    const long held = hold_back_unsynchronised(p, zones, cfg, *tree, *asleep, synchronised);
    if (waiting) *waiting += held;
    active = &synchronised;
  }

  AprLedger ledger;
  ledger.time = time;
  const AprTotals before = apr_totals(p);
  const std::size_t n0 = p.size();
  std::vector<std::array<std::size_t, 2>> leaves;
  std::vector<Vec<D>> moves;
  const bool want_leaves = cfg.relax_iterations > 0 || cfg.split_curvature;
  ledger.splits = split_particles(p, box, zones, cfg, tree, active, want_leaves ? &leaves : nullptr,
                                  cfg.split_curvature ? &moves : nullptr);
  if (cfg.split_curvature && !leaves.empty()) {
    // The curvature shifts moved the new children's centre of mass (and r x m v): take the
    // smallest mass-weighted correction that restores both.
    std::vector<std::size_t> idx;
    std::vector<Vec<D>> dx;
    for (std::size_t k = 0; k < leaves.size(); ++k)
      for (const std::size_t c : leaves[k]) idx.push_back(c), dx.push_back(moves[k]);
    std::vector<Vec<D>> kept = dx;
    restore_centre_and_spin(p, idx, kept);
    for (std::size_t c = 0; c < idx.size(); ++c) {
      p.pos[idx[c]] += kept[c] - dx[c];
      box.wrap(p.pos[idx[c]]);
    }
    for (std::size_t k = 0; k < leaves.size(); ++k) moves[k] = 0.5 * (kept[2 * k] + kept[2 * k + 1]);
  }
  if (!leaves.empty()) {  // the children relax at the h they will have: their ramp scale first
    std::vector<std::size_t> children;
    for (const auto& [a, b] : leaves) children.insert(children.end(), {a, b});
    set_h_scale(p, zones, cfg, &children);
  }
  if (cfg.relax_iterations > 0) relax_children(p, box, cfg, leaves, cfg.split_curvature ? &moves : nullptr);

  // Candidates for merging: the active particles and every child made by the split.
  std::vector<char> is_candidate(p.size(), active ? 0 : 1);
  if (active) {
    for (int i : *active) is_candidate[i] = 1;
    std::fill(is_candidate.begin() + static_cast<std::ptrdiff_t>(n0), is_candidate.end(), 1);
  }
  std::vector<char> drop(p.size(), 0);
  merge_particles(p, box, zones, cfg, is_candidate, drop, ledger);
  if (ledger.merges > 0) p.remove_if(drop);

  set_h_scale(p, zones, cfg);
  ledger.set_change(before, apr_totals(p));
  ledger.n_level = count_levels(p, cfg.max_level);
  return ledger;
}

#define APRSPH_INSTANTIATE_APR(D)                                                                   \
  template AprLedger apr_update<D>(ParticleSet<D>&, const Box<D>&, AprConfig<D>&, double,          \
                                   const NeighbourTree<D>*, const std::vector<int>*,               \
                                   const PointMassSet<D>*, const std::vector<char>*, long*);      \
  template std::vector<long> count_levels<D>(const ParticleSet<D>&, int);
APRSPH_INSTANTIATE_APR(1)
APRSPH_INSTANTIATE_APR(2)
APRSPH_INSTANTIATE_APR(3)
#undef APRSPH_INSTANTIATE_APR

}  // namespace aprsph
