// The velocity gradient of each particle for the physical viscosity (two first derivatives:
// Flebbe et al. 1994; Lodato & Price 2010, sec. 3.2):
// (dv^a/dx^b)_i = -(1/(Omega_i rho_i)) sum_j m_j (v_i - v_j)^a (x_i - x_j)^b / r dW/dr(r, h_i),
// exact for a linear velocity field in the continuum limit. Run after the density pass (h, rho and
// Omega of the active particles converged) and before the force pass, which reads it.
#pragma once
#include <vector>

#include "solver/hydro/hydro_config.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

template <int D>
void compute_velocity_gradient(ParticleSet<D>& p, const NeighbourTree<D>& tree, const HydroConfig& cfg,
                               const std::vector<Vec<D>>& vel, const std::vector<int>& active) {
  p.enable(Module::viscosity);
  kernels::dispatch<D>(cfg.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    using MatD = typename ParticleSet<D>::MatD;
    const bool use_cells = cfg.neighbour_cells && tree.size() == p.size();
    std::vector<int> cell_nodes, offsets, members;
    if (use_cells) tree.group_by_cell(active, kCellSize, cell_nodes, offsets, members);
    const int n_groups = use_cells ? static_cast<int>(cell_nodes.size()) : static_cast<int>(active.size());
    const double half_lmin = 0.5 * tree.box().min_periodic_length();
    // vel named shared: clang 14 does not capture into the region what only nested lambdas use.
#pragma omp parallel if (active.size() > static_cast<std::size_t>(kParallelPairThreshold<D>)) shared(vel)
    {
      std::vector<Neighbour<D>> nb;
      CellCache<D> cache;
      std::vector<int> sel;
      auto add = [&](int i, int j, double r2, const Vec<D>& dx, double hinv, MatD& g) {
        if (j == i || r2 <= 0.0) return;
        const double r = std::sqrt(r2);
        const double q = r * hinv;
        if (q >= K::kSupport) return;
        g += (p.mass[j] * K::df(q) / r) * (vel[i] - vel[j]) * dx.transpose();
      };
      auto one = [&](int i, CellCache<D>* cc) {
        const double h = p.h[i], hinv = 1.0 / h;
        MatD g = MatD::Zero();
        if (cc) {
          const Vec<D> xi = p.pos[i];
          const double rad = K::kSupport * h;
          cc->select(xi, rad * rad, sel);
          for (int k : sel) add(i, cc->j[k], cc->r2[k], cc->dx(xi, k), hinv, g);
        } else {
          tree.gather(p.pos[i], K::kSupport * h, nb);
          for (const auto& n : nb) add(i, n.j, n.r2, n.dx, hinv, g);
        }
        const double grad_norm = K::norm() * K::ipow(hinv) * hinv;  // dW/dr = grad_norm df(q)
        p.dvdx[i] = (-grad_norm / (p.omega[i] * p.rho[i])) * g;
      };
#pragma omp for schedule(dynamic, 1)
      for (int gi = 0; gi < n_groups; ++gi) {
        if (!use_cells) {
          one(active[gi], nullptr);
          continue;
        }
        const int b = offsets[gi], e = offsets[gi + 1];
        Vec<D> lo, hi;
        double hq;
        cell_extent(p.pos, p.h, members, b, e, lo, hi, hq);
        const bool cached = K::kSupport * hq < half_lmin;
        if (cached) tree.collect_gather(lo, hi, K::kSupport * hq, cache);
        for (int a = b; a < e; ++a) one(members[a], cached ? &cache : nullptr);
      }
    }
  });
}

}  // namespace aprsph
