// Merging: per level, a binary kd-tree split at the median pairs up particles that should be
// coarser; a pair whose centre of mass is in a coarser zone becomes one particle (Nealon & Price 2025,
// sec. 2.3), here with energy-conserving and optional angular-momentum-conserving variants.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <unordered_map>
#include <vector>

#include "solver/apr/apr_ledger.hpp"
#include "solver/apr/apr_spin.hpp"
#include "solver/apr/apr_zones.hpp"
#include "solver/neighbours/neighbour_tree.hpp"

namespace aprsph {

// Pairs `idx` by recursive bisection at the (even) median along the longest axis of the bounding
// box of `pos`, down to leaves of two (O(N log N)); at most one particle is left unpaired.
// An explicit stack keeps deep, lopsided distributions off the call stack.
template <int D>
std::vector<std::array<int, 2>> merge_pairs(const std::vector<Vec<D>>& pos, std::vector<int> idx) {
  std::vector<std::array<int, 2>> pairs;
  std::vector<std::pair<int, int>> stack{{0, static_cast<int>(idx.size())}};
  while (!stack.empty()) {
    const auto [b, e] = stack.back();
    stack.pop_back();
    if (e - b < 2) continue;
    if (e - b == 2) {
      pairs.push_back({idx[b], idx[b + 1]});
      continue;
    }
    Vec<D> lo = pos[idx[b]], hi = lo;
    for (int k = b; k < e; ++k) {
      lo = lo.cwiseMin(pos[idx[k]]);
      hi = hi.cwiseMax(pos[idx[k]]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    // Split at the median rounded to an even count on the left, so that every subset but the last
    // is even and a tree leaves at most one particle unpaired. (A split at the centre of mass left
    // odd subsets: after ten levels split at once, one orphan per level paired with another
    // cloud's and was deferred for ever.)
    auto first = idx.begin() + b, last = idx.begin() + e;
    auto mid = first + 2 * ((e - b + 2) / 4);
    std::nth_element(first, mid, last, [&](int x, int y) {
      return pos[x][axis] < pos[y][axis] || (pos[x][axis] == pos[y][axis] && x < y);
    });
    const int m_idx = static_cast<int>(mid - idx.begin());
    stack.push_back({m_idx, e});
    stack.push_back({b, m_idx});
  }
  return pairs;
}

// Candidates' positions for the pairing, unwrapped about the nearest zone centre (minimum image):
// fine particles leaving a zone that straddles a periodic edge lie on both sides of it, and in
// wrapped coordinates the bisection put neighbours across the edge into different halves, so
// they were never paired (each waited, deferred, for a partner further away).
template <int D>
std::vector<Vec<D>> unwrapped_about_zones(const ParticleSet<D>& p, const Box<D>& box, const std::vector<int>& idx,
                                          const std::vector<Vec<D>>& centres) {
  std::vector<Vec<D>> y(p.size(), Vec<D>::Zero());
  for (int i : idx) {
    y[i] = p.pos[i];
    double best = INFINITY;
    for (const auto& c : centres) {
      const Vec<D> d = box.separation(p.pos[i], c);
      if (d.squaredNorm() < best) best = d.squaredNorm(), y[i] = c + d;
    }
  }
  return y;
}

// A particle's smoothing length without the h ramp's scale (apr_update.cpp, set_h_scale).
template <int D>
double unscaled_h(const ParticleSet<D>& p, int i) {
  return p.h_scale.size() == p.size() ? p.h[i] / std::pow(p.h_scale[i], 1.0 / D) : p.h[i];
}

namespace detail {

// The merged state of a pair, before it is written.
template <int D>
struct MergedPair {
  Vec<D> x, v, acc;
  Vec<D> acc_ext = Vec<D>::Zero();  // the point masses' share of acc (with gravity)
  double m, h, u, dudt, alpha, divv, rho;
  std::array<double, 3> spin;
};

// Mass-weighted averages: momentum M v_c = m_a v_a + m_b v_b is conserved; the kinetic energy lost
// is mu/2 |v_a - v_b|^2 with mu = m_a m_b / M (written this way: no cancellation).
template <int D>
MergedPair<D> merged_state(const ParticleSet<D>& p, const Box<D>& box, int a, int b, bool energy_conserving) {
  MergedPair<D> s;
  const double ma = p.mass[a], mb = p.mass[b];
  s.m = ma + mb;
  const double fa = ma / s.m, fb = mb / s.m;
  const Vec<D> dx = box.separation(p.pos[b], p.pos[a]);
  s.x = p.pos[a] + fb * dx;
  box.wrap(s.x);
  s.v = fa * p.vel[a] + fb * p.vel[b];
  s.acc = fa * p.acc[a] + fb * p.acc[b];
  // The point masses' share averaged like acc, so that acc - acc_ext (the pairs' forces, which
  // sum to zero) stays what the pair carried when the step refreshes the pull at the new position;
  // keeping a's share instead unbalanced the momentum by m (acc_ext_a - acc_ext_b) / 2 per merge.
  if (p.enabled(Module::gravity)) s.acc_ext = fa * p.acc_ext[a] + fb * p.acc_ext[b];
  s.u = fa * p.u[a] + fb * p.u[b];
  const Vec<D> dv = p.vel[a] - p.vel[b];
  const double mu = ma * mb / s.m;
  if (energy_conserving) s.u += 0.5 * mu * dv.squaredNorm() / s.m;
  s.dudt = fa * p.dudt[a] + fb * p.dudt[b];
  s.alpha = std::max(p.alpha[a], p.alpha[b]);  // keep the stronger dissipation where flow is unsettled
  s.divv = fa * p.divv[a] + fb * p.divv[b];
  s.rho = fa * p.rho[a] + fb * p.rho[b];
  // Inverse of h_child = h 2^(-1/D), from the unscaled h of the h ramp (set_h_scale rescales it).
  s.h = 0.5 * (unscaled_h(p, a) + unscaled_h(p, b)) * std::pow(2.0, 1.0 / D);
  // Internal spin sum_k m_k (x_k - x_c) x (v_k - v_c) = mu (x_a - x_b) x (v_a - v_b).
  s.spin = cross3<D>(Vec<D>(-mu * dx), dv);
  return s;
}

template <int D>
void write_merged(ParticleSet<D>& p, int a, int b, const MergedPair<D>& s) {
  p.parent_id[a] = std::min(p.id[a], p.id[b]);
  p.id[a] = p.ids.take();
  p.pos[a] = s.x;
  p.vel[a] = s.v;
  p.acc[a] = s.acc;
  if (p.enabled(Module::gravity)) p.acc_ext[a] = s.acc_ext;
  p.mass[a] = s.m;
  p.h[a] = s.h;
  p.u[a] = s.u;
  p.dudt[a] = s.dudt;
  p.alpha[a] = s.alpha;
  p.divv[a] = s.divv;
  p.rho[a] = s.rho;
  p.level[a] = static_cast<std::int8_t>(p.level[a] - 1);
}

// Pairs the candidates `idx` that share a parent (in order of appearance; particles without a
// parent, as at t = 0, never pair here) and lie within `max_distance(a, b)` of each other, and
// removes them from `idx`. Siblings that have drifted apart (shear) stay in `idx` for the kd-tree,
// so they can still merge with closer particles.
template <int D, class F>
std::vector<std::array<int, 2>> take_sibling_pairs(const ParticleSet<D>& p, const Box<D>& box, std::vector<int>& idx,
                                                   F&& max_distance) {
  std::vector<std::array<int, 2>> pairs;
  std::unordered_map<ParticleId, int> first;  // parent id -> the first candidate seen, -1 once paired
  std::vector<char> taken(p.size(), 0);
  for (int i : idx) {
    if (p.parent_id[i] == 0) continue;
    const auto [it, fresh] = first.emplace(p.parent_id[i], i);
    if (fresh || it->second < 0) continue;
    if (box.separation(p.pos[it->second], p.pos[i]).norm() > max_distance(it->second, i)) continue;
    pairs.push_back({it->second, i});
    taken[it->second] = taken[i] = 1;
    it->second = -1;
  }
  idx.erase(std::remove_if(idx.begin(), idx.end(), [&](int i) { return taken[i] != 0; }), idx.end());
  return pairs;
}

}  // namespace detail

// Merges, from the finest level down, pairs of candidates whose centre of mass lies at least
// cfg.buffer inside a coarser zone. The merged particle takes the first slot of the pair (and may
// merge again at the next level); the second is flagged in `drop` (size() entries) for removal.
template <int D>
void merge_particles(ParticleSet<D>& p, const Box<D>& box, const AprZones<D>& zones, const AprConfig<D>& cfg,
                     const std::vector<char>& is_candidate, std::vector<char>& drop, AprLedger& ledger) {
  const bool spin_exact = cfg.angular_mode == AngularMode::redistribute && D > 1;
  NeighbourTree<D> tree;
  bool tree_built = false;
  std::vector<Neighbour<D>> nb;
  std::vector<int> recipients;
  // The candidates by level in one pass over the particles (a pass per level cost max_level
  // passes: 10 at the default). Each level's list is in index order, and a pair merged at one
  // level joins the next level's list in its place, so every level sees the candidates the
  // scan of all particles gave.
  std::vector<std::vector<int>> by_level(static_cast<std::size_t>(cfg.max_level) + 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int level = p.level[i];
    if (is_candidate[i] && level >= 1 && level <= cfg.max_level && !p.fixed[i]) by_level[level].push_back(static_cast<int>(i));
  }
  std::vector<int> merged;
  for (int level = cfg.max_level; level >= 1; --level) {
    std::vector<int> idx;
    for (const int i : by_level[level])
      if (!drop[i] && zones.target(p.pos[i]) < level) idx.push_back(i);
    if (idx.size() < 2) continue;
    // The unscaled h: the h ramp gives children near the boundary the coarse h, and 1.5 coarse
    // h let a 1D Sod run merge two interleaved pairs into particles 0.15 h apart.
    auto max_distance = [&](int a, int b) { return cfg.merge_radius_h * std::min(unscaled_h(p, a), unscaled_h(p, b)); };
    std::vector<std::array<int, 2>> pairs;
    if (cfg.merge_siblings && !cfg.defects.apr_merge_tree_only)
      pairs = detail::take_sibling_pairs(p, box, idx, max_distance);
    const std::vector<Vec<D>> y = unwrapped_about_zones(p, box, idx, zones.centres());
    for (const auto& pr : merge_pairs<D>(y, std::move(idx))) pairs.push_back(pr);
    for (const auto& pr : pairs) {
      const int a = pr[0], b = pr[1];
      if (box.separation(p.pos[a], p.pos[b]).norm() > max_distance(a, b)) {
        ++ledger.deferred;  // not neighbours: wait for a pairing of adjacent particles
        continue;
      }
      auto s = detail::merged_state(p, box, a, b, cfg.energy_conserving_merge && !cfg.defects.apr_merge_no_energy_fix);
      if (cfg.defects.apr_merge_own_pull && p.enabled(Module::gravity)) s.acc_ext = p.acc_ext[a];
      if (zones.target(s.x, cfg.buffer) >= level) continue;
      if (spin_exact) {
        if (!tree_built) tree.build(p.pos, p.h, box), tree_built = true;
        tree.gather(s.x, cfg.spin_radius_h * s.h, nb);
        recipients.clear();
        for (const auto& n : nb)
          if (n.j != a && n.j != b && !drop[n.j] && !p.fixed[n.j]) recipients.push_back(n.j);
        const auto kick = spin_kick(p, box, recipients, s.x, s.spin);
        const double u_after = s.u - (cfg.energy_conserving_merge && !cfg.defects.apr_merge_no_energy_fix ? kick.d_kinetic / s.m : 0.0);
        if (!kick.ok || !(u_after > 0.0)) {
          ++ledger.deferred;  // try again next update, when the neighbourhood has changed
          continue;
        }
        for (std::size_t r = 0; r < recipients.size(); ++r) p.vel[recipients[r]] += kick.dv[r];
        s.u = u_after;
      }
      for (int k = 0; k < 3; ++k) ledger.spin_merged[k] += s.spin[k];
      detail::write_merged(p, a, b, s);
      drop[b] = 1;
      ++ledger.merges;
      if (is_candidate[a] && level >= 2) merged.push_back(a);
    }
    if (!merged.empty()) {
      std::sort(merged.begin(), merged.end());
      std::vector<int>& next = by_level[level - 1];
      std::vector<int> joined(next.size() + merged.size());
      std::merge(next.begin(), next.end(), merged.begin(), merged.end(), joined.begin());
      next.swap(joined);
      merged.clear();
    }
  }
}

}  // namespace aprsph
