// Relaxation of new children only: a few particle-shifting steps (Lind et al. 2012, J. Comp. Phys.
// 231, 1499, eq. 20 with the density gradient) that move the children towards the arrangement
// in which their kernel density is even, while momentum and every other particle stay untouched.
// Cost: one tree build and one gather per child per update, one or two density sums per child
// and one small solve per iteration.
//
// Each pair's move has two parts:
// - its separation (the children move apart or around their centre of mass), from the density at
//   the children's own h: the pair's arrangement against the fine lattice around it;
// - with AprConfig::relax_translate, its translation, the mean of its children's shifts at the h
//   they will have with the h ramp (coarse h at the boundary). In 1D the density of a lattice
//   whose spacing halves at a plane x_b is off by (dx^2/32) W'(x - x_b) (the midpoint rule's end
//   corrections of the two lattices, Euler-Maclaurin): a dipole about the plane, seen at the coarse
//   h. A displacement field xi changes the kernel density by -rho (W * xi)', so the dipole is undone
//   by moving the first fine particles as a whole, i.e. their pairs' centres of mass; moving
//   pairs about their own centres only adds quadrupoles. The centre of mass and the angular
//   momentum of all the new children together are then restored exactly (restore_centre_and_spin;
//   at rest the splits on opposite sides of a zone need opposite translations, so it is ~0 there;
//   a lone pair, as at a moving zone's leading edge, cannot translate at all).
// Static box peak blip (1D nx 64 / 2D 24^2 / 3D 10^3): separation only 1.76 / 0.93 / 2.66%; with
// the translation 1.20 / 0.58 / 0.81% (1.16 / 0.57 / 0.81% with the catalogue's gradient limit
// 0.05). Separation and translation both at the ramped h gave 1.32 / 0.56 / 0.83% but tripled the
// Mach-2 sweep's velocity noise (0.54 -> 1.63%).
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "solver/apr/apr_config.hpp"
#include "solver/apr/apr_merge.hpp"
#include "solver/neighbours/neighbour_tree.hpp"

namespace aprsph {

// The smallest mass-weighted change to the moves dx_i of particles `idx` (minimising
// sum m_i |dx_i' - dx_i|^2) after which sum m_i dx_i' = 0 and, in 2D and 3D, sum m_i dx_i' x v_i = 0:
// dx_i' = dx_i - B_i theta with B_i = [I, R(v_i)], R(v) mu = v x mu (2D: mu (v_y, -v_x)), and
// theta from the normal equations (sum m B^T B) theta = sum m B^T dx. Moving particles at fixed
// velocity then changes neither the centre of mass nor r x m v. The system is singular where the
// velocities are all equal (the angular constraint follows from the first); the complete
// orthogonal decomposition gives the minimum-norm solution, which still meets every constraint.
template <int D>
void restore_centre_and_spin(const ParticleSet<D>& p, const std::vector<std::size_t>& idx, std::vector<Vec<D>>& dx) {
  constexpr int kSpin = D == 3 ? 3 : (D == 2 ? 1 : 0);
  constexpr int kK = D + kSpin;
  using Mat = Eigen::Matrix<double, D, kK>;
  // Velocities relative to the particles' mass-weighted mean: with sum m dx' = 0 the spin
  // constraint is the same, and a uniform boost changes the solve only by rounding (in a fast
  // frame, a disc's orbit, the absolute velocities made spin columns of the bulk speed's size
  // whose differences carry the constraint).
  Vec<D> mean_v = Vec<D>::Zero();
  double mass = 0.0;
  for (const std::size_t i : idx) mean_v += p.mass[i] * p.vel[i], mass += p.mass[i];
  if (mass > 0.0) mean_v /= mass;
  auto b_of = [&](std::size_t i) {
    Mat b = Mat::Zero();
    b.template leftCols<D>().setIdentity();
    const Vec<D> v = p.vel[i] - mean_v;
    if constexpr (D == 2) {
      b(0, 2) = v[1];
      b(1, 2) = -v[0];
    } else if constexpr (D == 3) {
      b(0, 4) = -v[2], b(0, 5) = v[1];
      b(1, 3) = v[2], b(1, 5) = -v[0];
      b(2, 3) = -v[1], b(2, 4) = v[0];
    }
    return b;
  };
  Eigen::Matrix<double, kK, kK> m = Eigen::Matrix<double, kK, kK>::Zero();
  Eigen::Matrix<double, kK, 1> g = Eigen::Matrix<double, kK, 1>::Zero();
  for (std::size_t a = 0; a < idx.size(); ++a) {
    const Mat b = b_of(idx[a]);
    m += p.mass[idx[a]] * b.transpose() * b;
    g += p.mass[idx[a]] * b.transpose() * dx[a];
  }
  Eigen::Matrix<double, kK, 1> theta;
  if constexpr (kSpin == 0)
    theta = g / m(0, 0);  // 1D: the mass-weighted mean move
  else
    theta = m.completeOrthogonalDecomposition().solve(g);
  for (std::size_t a = 0; a < idx.size(); ++a) dx[a] -= b_of(idx[a]) * theta;
}

// Shifts the children of the pairs (a, b) in `pairs`. A child's shift at smoothing length H is
// s(H) = -f H^2 grad(rho)/rho from the kernel density of its current neighbours at H, capped at
// 0.1 H per step. With h_own the child's unscaled h and h_ramp its h with the ramp's scale (which
// set_h_scale has already given it), child a of a pair moves by
// (s_a(h_own) - s_b(h_own))/2 + [relax_translate] (s_a(h_ramp) + s_b(h_ramp))/2, b by the mirror
// image of the first term and the same second term, each child at most a quarter of the pair's
// separation in all; then the translations are corrected by restore_centre_and_spin.
// `placed`, if given, is each pair's common shift since the split (the curvature correction):
// the parents' gradient is taken with the pairs where the parents were.
template <int D>
void relax_children(ParticleSet<D>& p, const Box<D>& box, const AprConfig<D>& cfg,
                    const std::vector<std::array<std::size_t, 2>>& pairs,
                    const std::vector<Vec<D>>* placed = nullptr) {
  if (cfg.relax_iterations <= 0 || pairs.empty()) return;
  NeighbourTree<D> tree;
  tree.build(p.pos, p.h, box);
  std::vector<Neighbour<D>> nb;
  const double support = kernels::support_radius(cfg.kernel);
  const std::size_t n = 2 * pairs.size();
  std::vector<std::size_t> idx(n);
  std::vector<double> h_own(n), h_ramp(n);
  // Neighbour lists once, a little wider than the support at the larger h (a child moves < 0.1 h
  // per step and at most a quarter of its pair's separation in all).
  std::vector<std::vector<int>> lists(n);
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t i = pairs[c / 2][c % 2];
    idx[c] = i;
    h_ramp[c] = p.h[i];
    h_own[c] = unscaled_h(p, static_cast<int>(i));
    tree.gather(p.pos[i], (support + 0.5) * std::max(h_own[c] * std::pow(2.0, 1.0 / D), h_ramp[c]), nb);
    for (const auto& q : nb)
      if (static_cast<std::size_t>(q.j) != i) lists[c].push_back(q.j);
  }
  // Which pair each child belongs to, for the reference gradient below.
  std::unordered_map<int, int> pair_of;
  for (std::size_t c = 0; c < n; ++c) pair_of[static_cast<int>(idx[c])] = static_cast<int>(c / 2);
  std::vector<Vec<D>> centre(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    centre[k] = p.pos[pairs[k][0]] + 0.5 * box.separation(p.pos[pairs[k][1]], p.pos[pairs[k][0]]);
    if (placed) centre[k] -= (*placed)[k];
  }
  kernels::dispatch<D>(cfg.kernel, [&](auto kern) {
    using K = decltype(kern);
    // The density gradient the parents gave before the split, at child c's place and at the
    // parent's h: every new pair counted as one particle of their summed mass at its centre of
    // mass. That is the flow's own gradient; the split's error is the rest.
    auto parents_gradient = [&](std::size_t c, double hi) {
      const Vec<D> x = p.pos[idx[c]];
      Vec<D> grad = Vec<D>::Zero();
      auto add = [&](const Vec<D>& at, double m) {
        const Vec<D> dx = box.separation(x, at);
        const double r = dx.norm();
        if (r < K::kSupport * hi && r > 0.0) grad += m * K::dw(r, hi) / r * dx;
      };
      const int own = static_cast<int>(c / 2);
      add(centre[own], p.mass[pairs[own][0]] + p.mass[pairs[own][1]]);
      for (int j : lists[c]) {
        const auto f = pair_of.find(j);
        if (f == pair_of.end())
          add(p.pos[j], p.mass[j]);
        else if (f->second != own && static_cast<std::size_t>(j) == pairs[f->second][0])
          add(centre[f->second], p.mass[pairs[f->second][0]] + p.mass[pairs[f->second][1]]);
      }
      return grad;
    };
    // Child c's shift at h: s = -f h^2 (grad rho - g0)/rho, capped at 0.1 h per step. For the
    // translation g0 is the parents' gradient, so only the gradient the split added moves the pair,
    // not a resolved physical one (a 1e-4 sound wave's: 20 steps at factor 0.3 otherwise displace
    // 1D children by ~6% of the wave's displacement; its reflection rose from 5.6e-3 to 7.8e-3 at
    // gradient limit 0.1, from 3.7e-3 to 5.2e-3 at 0.05, the defect apr_relax_no_reference).
    // The separation takes g0 = 0: a smooth gradient cancels between the two children, and near
    // a sharp one the parents' gradient at the parent's h is not the one at the child's (1D Sod:
    // subtracting it raised the zone's L1(rho) from 4.74e-3 to 5.12e-3).
    // A child that sees a resolved gradient (|grad rho| h / rho, or |g0| h / rho, above
    // relax_gradient_limit: a shock, contact or rarefaction, not a split's arrangement error of a
    // few per cent) is flow, not noise: no shift. Each part tests its own h, so a child at the
    // boundary, whose own kernel sees the coarse lattice (|grad rho| h / rho ~ 0.1 in 1D), keeps
    // its separation at a limit of 0.05 but still translates: in 1D its separation moves made
    // the boundary's peak density error worse (first step, 1D lattice of 64, unit test
    // TranslationEvensTheBoundaryDipoleIn1D: separation only 1.76% without a limit, 1.46% at 0.05;
    // with the translation 1.20% and 0.84%).
    auto shift = [&](std::size_t c, double hi, const Vec<D>* g0) {
      const std::size_t i = idx[c];
      double rho = K::w(0.0, hi) * p.mass[i];
      Vec<D> grad = Vec<D>::Zero();
      for (int j : lists[c]) {
        const Vec<D> dx = box.separation(p.pos[i], p.pos[j]);
        const double r = dx.norm();
        if (r >= K::kSupport * hi || r == 0.0) continue;
        rho += p.mass[j] * K::w(r, hi);
        grad += p.mass[j] * K::dw(r, hi) / r * dx;
      }
      const double seen = g0 ? std::max(grad.norm(), g0->norm()) : grad.norm();
      if (seen * hi > cfg.relax_gradient_limit * rho) return Vec<D>::Zero().eval();
      Vec<D> s = -cfg.relax_factor * hi * hi * (g0 ? (grad - *g0).eval() : grad) / rho;
      const double cap = 0.1 * hi;
      if (s.norm() > cap) s *= cap / s.norm();
      return s;
    };
    // Each child moves at most a quarter of the pair's separation in all: a physical density
    // gradient (a shock between the two children) otherwise pulls them far from their placement
    // (50 steps at a Sod discontinuity kicked the energy by 3e-3). The correction of the
    // translations comes after the cap, so it can exceed the cap by the (small) mean translation.
    std::vector<Vec<D>> move(n), total(n, Vec<D>::Zero()), g0(n, Vec<D>::Zero());
    std::vector<double> limit(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k)
      limit[k] = 0.25 * box.separation(p.pos[pairs[k][0]], p.pos[pairs[k][1]]).norm();
    if (cfg.relax_translate && !cfg.defects.apr_relax_no_reference)
      for (std::size_t c = 0; c < n; ++c) g0[c] = parents_gradient(c, h_own[c] * std::pow(2.0, 1.0 / D));
    auto capped = [&](std::size_t c, const Vec<D>& m) {
      const Vec<D> next = total[c] + m;
      const double l = limit[c / 2];
      return next.norm() > l ? (next * (l / next.norm()) - total[c]).eval() : m;
    };
    for (int it = 0; it < cfg.relax_iterations; ++it) {
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const std::size_t a = 2 * k, b = 2 * k + 1;
        const Vec<D> apart = 0.5 * (shift(a, h_own[a], nullptr) - shift(b, h_own[b], nullptr));
        if (!cfg.relax_translate) {
          move[a] = capped(a, apart);
          move[b] = -move[a];
          continue;
        }
        const Vec<D> along = 0.5 * (shift(a, h_ramp[a], &g0[a]) + shift(b, h_ramp[b], &g0[b]));
        move[a] = capped(a, along + apart);
        move[b] = capped(b, along - apart);
      }
      if (cfg.relax_translate) restore_centre_and_spin(p, idx, move);
      for (std::size_t c = 0; c < n; ++c) {
        total[c] += move[c];
        p.pos[idx[c]] += move[c];
        box.wrap(p.pos[idx[c]]);
      }
    }
  });
}

}  // namespace aprsph
