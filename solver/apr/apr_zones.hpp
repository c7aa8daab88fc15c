// AprZones<D>: the regions with their centres resolved for one update, mapping a position to the
// refinement level it should have (Nealon & Price 2025, rules 1-3).
#pragma once
#include <algorithm>
#include <vector>

#include "solver/apr/apr_config.hpp"

namespace aprsph {

template <int D>
class AprZones {
 public:
  AprZones(const AprConfig<D>& cfg, const Box<D>& box, std::vector<Vec<D>> centres)
      : cfg_(cfg), box_(box), centres_(std::move(centres)) {}

  // Target level at x. `margin` >= 0 moves every boundary by that distance towards the coarse
  // side (outwards when refining, inwards when derefining), which is the merge hysteresis.
  // `normal` receives the boundary normal of the region that decides the level, `distance` the
  // distance from that region's centre.
  int target(const Vec<D>& x, double margin = 0.0, Vec<D>* normal = nullptr, double* distance = nullptr) const {
    const double dr = cfg_.mode == AprMode::refine ? margin : -margin;
    int best = 0, owner = -1;
    for (std::size_t r = 0; r < centres_.size(); ++r) {
      const int d = cfg_.regions[r].depth(x, centres_[r], box_, dr, nullptr, cfg_.defects.apr_zone_raw_distance);
      if (owner < 0 || d > best) best = d, owner = static_cast<int>(r);
    }
    if (normal || distance) {
      Vec<D> n = Vec<D>::UnitX();
      double r = 0.0;
      if (owner >= 0) cfg_.regions[owner].depth(x, centres_[owner], box_, dr, &n, cfg_.defects.apr_zone_raw_distance, &r);
      if (normal) *normal = n;
      if (distance) *distance = r;
    }
    // Several regions: the deepest zone wins (finest level refining, coarsest derefining).
    return cfg_.mode == AprMode::refine ? std::min(best, cfg_.max_level)
                                        : std::max(cfg_.max_level - best, 0);
  }

  const std::vector<Vec<D>>& centres() const { return centres_; }

 private:
  const AprConfig<D>& cfg_;
  Box<D> box_;
  std::vector<Vec<D>> centres_;
};

}  // namespace aprsph
