// Cell caches (NeighbourTree::collect_* with CellCache::select*) give exactly the brute-force
// neighbour sets, with separations equal to Box::separation, on random, clustered and mixed-h
// (factor 2 and 16) sets, open and periodic; the cached density and force passes equal the
// per-particle tree walks bit for bit, whatever the thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "solver/hydro/density.hpp"
#include "solver/hydro/forces.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

template <int D>
void compare_cells(const std::vector<Vec<D>>& pos, const std::vector<double>& h, const Box<D>& box, int cell_size) {
  NeighbourTree<D> tree;
  tree.build(pos, h, box);
  std::vector<int> all(pos.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> nodes, offsets, members, sel;
  tree.group_by_cell(all, cell_size, nodes, offsets, members);
  ASSERT_EQ(members.size(), pos.size());
  CellCache<D> cache;
  int checked = 0;
  for (std::size_t g = 0; g + 1 < offsets.size(); g += 3) {
    Vec<D> lo = pos[members[offsets[g]]], hi = lo;
    double hq = 0.0;
    for (int a = offsets[g]; a < offsets[g + 1]; ++a) {
      lo = lo.cwiseMin(pos[members[a]]);
      hi = hi.cwiseMax(pos[members[a]]);
      hq = std::max(hq, h[members[a]]);
    }
    tree.collect_gather(lo, hi, 2.0 * hq, cache);
    for (int a = offsets[g]; a < offsets[g + 1]; ++a) {
      const int i = members[a];
      cache.select(pos[i], 4.0 * h[i] * h[i], sel);
      std::vector<int> got;
      for (int k : sel) {
        got.push_back(cache.j[k]);
        const Vec<D> dx = cache.dx(pos[i], k);
        ASSERT_EQ(dx, box.separation(pos[i], pos[cache.j[k]]));
        ASSERT_EQ(cache.r2[k], dx.squaredNorm());
      }
      std::sort(got.begin(), got.end());
      EXPECT_EQ(got, brute_force_gather(pos, box, pos[i], 2.0 * h[i])) << "gather i=" << i;
      ++checked;
    }
    tree.collect_symmetric(lo, hi, hq, 2.0, cache);
    for (int a = offsets[g]; a < offsets[g + 1]; ++a) {
      const int i = members[a];
      cache.select_symmetric(pos[i], h[i], 2.0, sel);
      std::vector<int> got;
      for (int k : sel) {
        got.push_back(cache.j[k]);
        ASSERT_EQ(cache.dx(pos[i], k), box.separation(pos[i], pos[cache.j[k]]));
      }
      // Tree order, like symmetric(): the same sequence.
      std::vector<Neighbour<D>> nb;
      tree.symmetric(pos[i], h[i], 2.0, nb);
      std::vector<int> walk;
      for (auto& n : nb) walk.push_back(n.j);
      EXPECT_EQ(got, walk) << "symmetric order i=" << i;
      std::sort(got.begin(), got.end());
      EXPECT_EQ(got, brute_force_symmetric(pos, h, box, pos[i], h[i], 2.0)) << "symmetric i=" << i;
    }
  }
  EXPECT_GT(checked, 0);
}

template <int D>
void run_cell_cases(bool periodic) {
  test_util::neighbour_scenes<D>(4242, periodic, [](const auto& pos, const auto& h, const Box<D>& box, bool first) {
    if (first) {
      for (int cs : {12, 40}) compare_cells(pos, h, box, cs);
    } else {
      compare_cells(pos, h, box, 12);
    }
  });
}

// A random gas with factor-2 masses and mixed h, run through density and forces with and without
// cell caches (and on 1 and 2 threads): every result must agree bit for bit.
template <int D>
void hydro_paths_agree(bool periodic, double h_factor, int n, bool subset) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0, 1);
  ParticleSet<D> base;
  Box<D> box;
  box.periodic.fill(periodic);
  const double h0 = 1.2 * std::pow(1.0 / n, 1.0 / D);
  for (int i = 0; i < n; ++i) {
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = u(rng) - 0.5;
    const double m = (u(rng) < 0.5 ? 1.0 : 0.5) / n;
    base.append(test_util::random_point(rng, box), v, m, u(rng) < 0.5 ? h0 : h0 * h_factor, 0.5 + u(rng));
    base.alpha.back() = u(rng);
  }
  std::vector<int> active;
  for (int i = 0; i < n; ++i)
    if (!subset || u(rng) < 0.3) active.push_back(i);
  struct Out {
    ParticleSet<D> p;
    std::vector<double> dt;
    DensityStats ds;
    ForceResult fr;
  };
  auto run = [&](bool cells, int threads) {
    Out o{base, std::vector<double>(n, 0.0), {}, {}};
    HydroConfig cfg;
    cfg.kernel = kernels::KernelKind::quintic;
    cfg.h_fact = 1.0;
    cfg.eos.gamma = 5.0 / 3.0;
    cfg.neighbour_cells = cells;
    omp_set_num_threads(threads);
    NeighbourTree<D> tree;
    tree.build(o.p.pos, o.p.h, box);
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    compute_density(o.p, tree, box, cfg, o.p.vel, all);
    tree.refit(o.p.pos, o.p.h);
    for (int i : active) o.p.h[i] *= 1.1;  // the subset pass then has work to do
    o.ds = compute_density(o.p, tree, box, cfg, o.p.vel, active);
    tree.refit(o.p.pos, o.p.h);
    o.fr = compute_forces(o.p, tree, cfg, o.p.vel, o.p.u, active, &o.dt);
    return o;
  };
  const Out ref = run(false, 1);
  for (auto [cells, threads] : {std::pair{true, 1}, std::pair{true, 2}, std::pair{false, 2}}) {
    const Out o = run(cells, threads);
    EXPECT_EQ(o.ds.iterations, ref.ds.iterations);
    EXPECT_EQ(o.ds.neighbours, ref.ds.neighbours);
    EXPECT_EQ(o.fr.pairs, ref.fr.pairs);
    EXPECT_EQ(o.fr.dt_min, ref.fr.dt_min);
    for (int i : active) {
      ASSERT_EQ(o.p.h[i], ref.p.h[i]) << i;
      ASSERT_EQ(o.p.rho[i], ref.p.rho[i]) << i;
      ASSERT_EQ(o.p.omega[i], ref.p.omega[i]) << i;
      ASSERT_EQ(o.p.divv[i], ref.p.divv[i]) << i;
      ASSERT_EQ(o.p.acc[i], ref.p.acc[i]) << i;
      ASSERT_EQ(o.p.dudt[i], ref.p.dudt[i]) << i;
      ASSERT_EQ(o.dt[i], ref.dt[i]) << i;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}

}  // namespace

TEST(NeighbourCells, MatchBruteForceOpen1D) { run_cell_cases<1>(false); }
TEST(NeighbourCells, MatchBruteForcePeriodic1D) { run_cell_cases<1>(true); }
TEST(NeighbourCells, MatchBruteForceOpen2D) { run_cell_cases<2>(false); }
TEST(NeighbourCells, MatchBruteForcePeriodic2D) { run_cell_cases<2>(true); }
TEST(NeighbourCells, MatchBruteForceOpen3D) { run_cell_cases<3>(false); }
TEST(NeighbourCells, MatchBruteForcePeriodic3D) { run_cell_cases<3>(true); }

TEST(NeighbourCells, HydroPassesBitIdentical) {
  hydro_paths_agree<3>(true, 2.0, 5000, false);
  hydro_paths_agree<3>(false, 16.0, 5000, false);
  hydro_paths_agree<3>(true, 2.0, 5000, true);
  hydro_paths_agree<2>(true, 16.0, 2000, false);
  hydro_paths_agree<1>(false, 2.0, 400, true);
}
