// Relaxation of new children only: a few particle-shifting steps (Lind et al. 2012, J. Comp. Phys.
// 231, 1499, eq. 20 with the density gradient) that move each new pair apart or around its centre
// of mass, so the children settle on the local arrangement while momentum, angular momentum and
// every other particle stay untouched. Cost: one tree build and one gather per child per update.
#pragma once
#include <array>
#include <cmath>
#include <vector>

#include "solver/apr/apr_config.hpp"
#include "solver/neighbours/neighbour_tree.hpp"

namespace aprsph {

// Shifts the pairs (a, b) in `pairs`: each child's shift is s = -f h^2 grad(rho)/rho from the
// kernel density of its current neighbours at its own h; the pair moves by the antisymmetric part
// (s_a - s_b)/2, +/- so the centre of mass stays exact. Shifts are capped at 0.1 h per step.
template <int D>
void relax_children(ParticleSet<D>& p, const Box<D>& box, const AprConfig<D>& cfg,
                    const std::vector<std::array<std::size_t, 2>>& pairs) {
  if (cfg.relax_iterations <= 0 || pairs.empty()) return;
  NeighbourTree<D> tree;
  tree.build(p.pos, p.h, box);
  std::vector<Neighbour<D>> nb;
  const double support = kernels::support_radius(cfg.kernel);
  // Neighbour lists once, a little wider than the support (the children move by < 0.1 h each).
  std::vector<std::vector<int>> lists(2 * pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k)
    for (int s = 0; s < 2; ++s) {
      const std::size_t i = pairs[k][s];
      tree.gather(p.pos[i], (support + 0.5) * p.h[i], nb);
      for (const auto& n : nb)
        if (static_cast<std::size_t>(n.j) != i) lists[2 * k + s].push_back(n.j);
    }
  kernels::dispatch<D>(cfg.kernel, [&](auto kern) {
    using K = decltype(kern);
    auto shift = [&](std::size_t i, const std::vector<int>& list) {
      double rho = K::w(0.0, p.h[i]) * p.mass[i];
      Vec<D> grad = Vec<D>::Zero();
      for (int j : list) {
        const Vec<D> dx = box.separation(p.pos[i], p.pos[j]);
        const double r = dx.norm();
        if (r >= K::kSupport * p.h[i] || r == 0.0) continue;
        rho += p.mass[j] * K::w(r, p.h[i]);
        grad += p.mass[j] * K::dw(r, p.h[i]) / r * dx;
      }
      // A resolved density gradient (|grad rho| h / rho above relax_gradient_limit: a shock or
      // contact, not a split's arrangement error of a few per cent) is flow, not noise: no shift.
      if (grad.norm() * p.h[i] > cfg.relax_gradient_limit * rho) return Vec<D>::Zero().eval();
      Vec<D> s = -cfg.relax_factor * p.h[i] * p.h[i] * grad / rho;
      const double cap = 0.1 * p.h[i];
      if (s.norm() > cap) s *= cap / s.norm();
      return s;
    };
    // Each child moves at most a quarter of the pair's separation in all: a physical density
    // gradient (a shock between the two children) otherwise pulls them far from their placement
    // (50 steps at a Sod discontinuity kicked the energy by 3e-3).
    std::vector<Vec<D>> move(pairs.size()), total(pairs.size(), Vec<D>::Zero());
    std::vector<double> limit(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k)
      limit[k] = 0.25 * box.separation(p.pos[pairs[k][0]], p.pos[pairs[k][1]]).norm();
    for (int it = 0; it < cfg.relax_iterations; ++it) {
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        move[k] = 0.5 * (shift(pairs[k][0], lists[2 * k]) - shift(pairs[k][1], lists[2 * k + 1]));
        const Vec<D> next = total[k] + move[k];
        if (next.norm() > limit[k]) move[k] = next * (limit[k] / next.norm()) - total[k];
        total[k] += move[k];
      }
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        p.pos[pairs[k][0]] += move[k];
        p.pos[pairs[k][1]] -= move[k];
        box.wrap(p.pos[pairs[k][0]]);
        box.wrap(p.pos[pairs[k][1]]);
      }
    }
  });
}

}  // namespace aprsph
