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

// The h ramp (AprConfig::h_ramp): h_scale = 1 + S(depth / w), S the smoothstep from 1 at the zone
// boundary to 0 at depth w = h_ramp h 2^(1/d), so the h constraint sees twice the mass at the
// boundary (the next coarser level's h) and the particle's own deeper in. The depth comes from
// bisection on the zone test with boundaries moved towards the fine side. w uses the particle's
// unscaled h (h / h_scale^(1/d)): with the scaled h, s raised h, which widened the ramp, which
// raised s again, and a Sod shock entering the ramp kicked the kinetic energy by 0.9% in one step.
template <int D>
void set_h_scale(ParticleSet<D>& p, const AprZones<D>& zones, const AprConfig<D>& cfg) {
  if (!(cfg.h_ramp > 0.0)) return;
  auto one = [&](std::size_t i) {
    const int level = p.level[i];
    const double w = cfg.h_ramp * p.h[i] * std::pow(2.0 / p.h_scale[i], 1.0 / D);
    double s = 1.0;
    if (zones.target(p.pos[i], -w) < level) {
      double lo = 0.0, hi = w;  // depth in [lo, hi)
      if (zones.target(p.pos[i]) < level) {
        hi = 0.0;
      } else {
        for (int it = 0; it < 12; ++it) {
          const double mid = 0.5 * (lo + hi);
          (zones.target(p.pos[i], -mid) >= level ? lo : hi) = mid;
        }
      }
      const double t = std::clamp(0.5 * (lo + hi) / w, 0.0, 1.0);
      s = 1.0 + (1.0 - t * t * (3.0 - 2.0 * t));
    }
    p.h_scale[i] = s;
  };
  // Every particle (a sleeping one's scale is read at its next density solve): the merge has
  // renumbered the particles, so the active list no longer applies.
  for (std::size_t i = 0; i < p.size(); ++i) one(i);
}

template <int D>
AprLedger apr_update(ParticleSet<D>& p, const Box<D>& box, AprConfig<D>& cfg, double time,
                     const NeighbourTree<D>* tree, const std::vector<int>* active) {
  cfg.validate();
  if (!p.apr_enabled()) {
    p.enable_apr();
    std::fill(p.level.begin(), p.level.end(), static_cast<std::int8_t>(cfg.default_level()));
  }
  std::vector<Vec<D>> centres;
  for (auto& r : cfg.regions) centres.push_back(r.update_centre(p, box, time));
  const AprZones<D> zones(cfg, box, std::move(centres));

  AprLedger ledger;
  ledger.time = time;
  const AprTotals before = apr_totals(p);
  const std::size_t n0 = p.size();
  std::vector<std::array<std::size_t, 2>> leaves;
  ledger.splits = split_particles(p, box, zones, cfg, tree, active, cfg.relax_iterations > 0 ? &leaves : nullptr);
  relax_children(p, box, cfg, leaves);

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
                                   const NeighbourTree<D>*, const std::vector<int>*);              \
  template std::vector<long> count_levels<D>(const ParticleSet<D>&, int);
APRSPH_INSTANTIATE_APR(1)
APRSPH_INSTANTIATE_APR(2)
APRSPH_INSTANTIATE_APR(3)
#undef APRSPH_INSTANTIATE_APR

}  // namespace aprsph
