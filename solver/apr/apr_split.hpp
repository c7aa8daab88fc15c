// Splitting: a particle below its target level becomes two children of half its mass, placed
// symmetrically about it along the zone boundary (Nealon & Price 2025, sec. 2.2 and fig. 1).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "solver/apr/apr_zones.hpp"
#include "solver/neighbours/neighbour_tree.hpp"

namespace aprsph {

// A unit vector perpendicular to the boundary normal n. In 3D the angle within the plane normal to
// n comes from the golden-ratio sequence frac(id phi) (Weyl/Fibonacci hashing): deterministic for
// an ID yet equidistributed, so children of neighbouring parents do not all line up.
template <int D>
Vec<D> split_direction(const Vec<D>& n, ParticleId id) {
  if constexpr (D == 1) {
    return Vec<D>::Ones();
  } else if constexpr (D == 2) {
    return Vec<D>(-n[1], n[0]);
  } else {
    int a = 0;
    n.cwiseAbs().minCoeff(&a);
    const Vec<D> e1 = n.cross(Vec<D>::Unit(a)).normalized();
    const Vec<D> e2 = n.cross(e1);
    // 2^64 / phi, so (id * kGolden) mod 2^64 / 2^64 = frac(id / phi) exactly in integer arithmetic.
    constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;
    const double frac = static_cast<double>((id * kGolden) >> 11) * 0x1.0p-53;
    const double theta = 2.0 * M_PI * frac;
    return std::cos(theta) * e1 + std::sin(theta) * e2;
  }
}

// Distance from particle i to its nearest other particle, from the tree (indices = particle
// indices); expands the search radius a few times, infinity if nothing is near.
template <int D>
double nearest_neighbour_distance(const NeighbourTree<D>& tree, const Vec<D>& x, int self, double h,
                                  std::vector<Neighbour<D>>& scratch) {
  double radius = 2.0 * h;
  for (int attempt = 0; attempt < 4; ++attempt, radius *= 2.0) {
    tree.gather(x, radius, scratch);
    double r2 = std::numeric_limits<double>::infinity();
    for (const auto& nb : scratch)
      if (nb.j != self) r2 = std::min(r2, nb.r2);
    if (r2 < std::numeric_limits<double>::infinity()) return std::sqrt(r2);
  }
  return std::numeric_limits<double>::infinity();
}

// Splits particle i once: i becomes the first child in place, the second is appended. The children
// carry half the mass, the parent's velocity, u, acc, dudt, alpha (so momentum, kinetic and thermal
// energy are unchanged) and h_child = h 2^(-1/D) (same density, h = h_fact (m/rho)^(1/D)); with
// `child_alpha` >= 0 their viscosity alpha starts at least there (AprConfig::child_alpha).
// Returns the index of the second child; `d` is the separation between the children, along the
// unit vector `t`. `defects`: test-only slips of the split (asymmetric placement, unequal masses,
// one ID for both children).
template <int D>
std::size_t split_once(ParticleSet<D>& p, const Box<D>& box, std::size_t i, const Vec<D>& t, double d,
                       const InjectedDefects& defects = {}, double child_alpha = -1.0) {
  const ParticleId parent = p.id[i];
  const Vec<D> x = p.pos[i];
  const std::size_t b = p.append_copy(i);
  const double m_child = 0.5 * p.mass[i];  // exact: halving only changes the exponent
  const double h_child = p.h[i] * std::pow(2.0, -1.0 / D);
  for (const std::size_t c : {i, b}) {
    p.mass[c] = m_child;
    p.h[c] = h_child;
    p.level[c] = static_cast<std::int8_t>(p.level[c] + 1);
    if (child_alpha >= 0.0) p.alpha[c] = std::max(p.alpha[c], child_alpha);
    p.parent_id[c] = parent;
    p.id[c] = p.ids.take();
  }
  if (defects.apr_child_mass) {
    p.mass[i] = m_child * (1.0 + 0x1.0p-20);
    p.mass[b] = 2.0 * m_child - p.mass[i];
  }
  if (defects.apr_duplicate_id) p.id[b] = p.id[i];
  p.pos[i] = x + 0.5 * d * t;
  p.pos[b] = x - 0.5 * d * t;
  if (defects.apr_asymmetric_split) {  // test-only: the centre of mass moves by d/2
    p.pos[i] = x + d * t;
    p.pos[b] = x;
  }
  box.wrap(p.pos[i]);
  box.wrap(p.pos[b]);
  return b;
}

// Direction of the k-th split of one particle within a single update (several levels at once).
// k = 0 is split_direction (perpendicular to the boundary normal n, Nealon & Price 2025); later
// splits turn to the directions not used yet: in 2D the normal, in 3D the second tangent n x t,
// then the normal, then round again. Splitting every level along the same tangent had put a 2D
// parent's 8 third-level children on one line, 1/16 of a spacing apart (2D static box, 3 levels:
// blip 136%).
template <int D>
Vec<D> nth_split_direction(const Vec<D>& n, ParticleId id, int k, const Vec<D>& previous) {
  const int axis = k % D;
  if (axis == 0) return split_direction<D>(n, id);
  if constexpr (D == 3) {
    if (axis == 1) return n.cross(previous).normalized();
  }
  return n;
}

// Common shift of both children of a split along t = nth_split_direction(k) at distance r from
// the zone centre (normal n), half-separation a (AprConfig::split_curvature). Children at x +- a t
// change the kernel density at second order by (a^2/2) d_i d_j (rho t_i t_j); a common shift xi
// changes it by -div(rho xi), so xi = (a^2/2) div(t t) cancels it in uniform gas. For the field
// of this rule (tangent to the spheres about the centre; in 3D the golden angle averages t t
// to (I - n n)/2 over neighbouring parents) div(t t) = -n/r; for the normal (a later split of
// several levels at once) div(n n) = (D - 1) n/r. Without it a whole zone split at once is
// short of mass by a^2/(2 r^2) in 3D (1.2% 1.6 spacings from the centre of a 16^3 box), and in
// 2D every tangential split pushes its pair out by a^2/(2r), which leaves a hole at the centre
// (2D static box: -3.4% at the central children). Capped at r/4 (r -> 0).
template <int D>
Vec<D> split_curvature_shift(const Vec<D>& n, double r, double a, int k) {
  if constexpr (D == 1) {
    return Vec<D>::Zero();
  } else {
    if (!(r > 0.0)) return Vec<D>::Zero();
    const bool normal_split = k % D == D - 1;
    const double xi = std::min((normal_split ? 0.5 * (D - 1) : -0.5) * a * a / r, 0.25 * r);
    return std::max(xi, -0.25 * r) * n;
  }
}

// Splits i (repeatedly, a level per round) until every descendant reaches its target level.
// `r_dir[a]` is the nearest-neighbour distance along the a-th direction of nth_split_direction
// (all r_nn of i at first); a split along a sets it to the children's separation, so the next
// split along a halves it again while the other directions keep theirs. `leaves`, if given,
// receives the pairs made by the last split of each branch (the new children) and `moves` (with
// AprConfig::split_curvature) each pair's summed curvature shift, its own and its ancestors'.
template <int D>
long split_to_target(ParticleSet<D>& p, const Box<D>& box, const AprZones<D>& zones, const AprConfig<D>& cfg,
                     std::size_t i, std::array<double, D> r_dir, int k = 0, Vec<D> previous = Vec<D>::Zero(),
                     std::vector<std::array<std::size_t, 2>>* leaves = nullptr,
                     std::vector<Vec<D>>* moves = nullptr, Vec<D> carried = Vec<D>::Zero()) {
  Vec<D> n;
  double r = 0.0;
  if (p.level[i] >= zones.target(p.pos[i], 0.0, &n, &r) || p.level[i] >= cfg.max_level) return 0;
  const int axis = k % D;
  const double d = std::min(cfg.split_h_factor * p.h[i], cfg.split_nn_factor * r_dir[axis]);
  const Vec<D> t = nth_split_direction<D>(n, p.id[i], k, previous);
  const std::size_t b = split_once(p, box, i, t, d, cfg.defects, cfg.child_alpha);
  if (cfg.split_curvature) {
    const Vec<D> xi = split_curvature_shift<D>(n, r, 0.5 * d, k);
    for (const std::size_t c : {i, b}) {
      p.pos[c] += xi;
      box.wrap(p.pos[c]);
    }
    carried += xi;
  }
  r_dir[axis] = std::min(r_dir[axis], d);
  const long below = split_to_target<D>(p, box, zones, cfg, i, r_dir, k + 1, t, leaves, moves, carried) +
                     split_to_target<D>(p, box, zones, cfg, b, r_dir, k + 1, t, leaves, moves, carried);
  if (below == 0 && leaves) {
    leaves->push_back({i, b});
    if (moves) moves->push_back(carried);
  }
  return 1 + below;
}

// Splits every candidate (all particles if `candidates` is null) that lies below its target level.
// The tree, if given, must index the current particles; otherwise one is built when first needed.
template <int D>
long split_particles(ParticleSet<D>& p, const Box<D>& box, const AprZones<D>& zones, const AprConfig<D>& cfg,
                     const NeighbourTree<D>* tree, const std::vector<int>* candidates,
                     std::vector<std::array<std::size_t, 2>>* leaves = nullptr,
                     std::vector<Vec<D>>* moves = nullptr) {
  const std::size_t n0 = p.size();
  const std::size_t n_cand = candidates ? candidates->size() : n0;
  std::vector<std::size_t> todo;
  for (std::size_t c = 0; c < n_cand; ++c) {
    const std::size_t i = candidates ? static_cast<std::size_t>((*candidates)[c]) : c;
    if (!p.fixed[i] && p.level[i] < std::min(zones.target(p.pos[i]), cfg.max_level)) todo.push_back(i);
  }
  if (todo.empty()) return 0;
  NeighbourTree<D> own;
  if (!tree || tree->permutation().size() != n0) {
    own.build(p.pos, p.h, box);
    tree = &own;
  }
  // Nearest-neighbour distances first, from the unmodified particles the tree indexes.
  std::vector<Neighbour<D>> scratch;
  std::vector<double> r_nn(todo.size());
  for (std::size_t k = 0; k < todo.size(); ++k)
    r_nn[k] = nearest_neighbour_distance(*tree, p.pos[todo[k]], static_cast<int>(todo[k]), p.h[todo[k]], scratch);
  long splits = 0;
  for (std::size_t k = 0; k < todo.size(); ++k) {
    std::array<double, D> r_dir;
    r_dir.fill(r_nn[k]);
    splits += split_to_target<D>(p, box, zones, cfg, todo[k], r_dir, 0, Vec<D>::Zero(), leaves, moves);
  }
  return splits;
}

}  // namespace aprsph
