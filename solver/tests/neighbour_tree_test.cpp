// The kd-tree's gather and symmetric queries equal brute force on random, clustered and mixed-h sets.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>

#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

template <int D>
void compare(const std::vector<Vec<D>>& pos, const std::vector<double>& h, const Box<D>& box) {
  NeighbourTree<D> tree;
  tree.build(pos, h, box);
  std::vector<Neighbour<D>> nb;
  for (std::size_t i = 0; i < pos.size(); i += 7) {
    tree.gather(pos[i], 2.0 * h[i], nb);
    std::vector<int> got;
    for (auto& n : nb) got.push_back(n.j);
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, brute_force_gather(pos, box, pos[i], 2.0 * h[i])) << "gather i=" << i;
    tree.symmetric(pos[i], h[i], 2.0, nb);
    got.clear();
    for (auto& n : nb) got.push_back(n.j);
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, brute_force_symmetric(pos, h, box, pos[i], h[i], 2.0)) << "symmetric i=" << i;
    for (auto& n : nb) EXPECT_NEAR(n.dx.squaredNorm(), n.r2, 1e-15);
  }
}

template <int D>
void run_cases(bool periodic) {
  test_util::neighbour_scenes<D>(12345, periodic,
                                 [](const auto& pos, const auto& h, const Box<D>& box, bool) { compare(pos, h, box); });
}

}  // namespace

TEST(NeighbourTree, MatchesBruteForceOpen1D) { run_cases<1>(false); }
TEST(NeighbourTree, MatchesBruteForcePeriodic1D) { run_cases<1>(true); }
TEST(NeighbourTree, MatchesBruteForceOpen2D) { run_cases<2>(false); }
TEST(NeighbourTree, MatchesBruteForcePeriodic2D) { run_cases<2>(true); }
TEST(NeighbourTree, MatchesBruteForceOpen3D) { run_cases<3>(false); }
TEST(NeighbourTree, MatchesBruteForcePeriodic3D) { run_cases<3>(true); }

TEST(NeighbourTree, MixedPeriodicityPerAxis) {
  std::mt19937_64 rng(7);
  Box<3> box;
  box.periodic = {true, false, true};
  std::vector<Vec<3>> pos;
  std::vector<double> h;
  for (int i = 0; i < 2000; ++i) {
    pos.push_back(test_util::random_point(rng, box));
    h.push_back(0.05);
  }
  compare(pos, h, box);
}

TEST(NeighbourTree, PermutationIsSpatiallyCoherent) {
  std::mt19937_64 rng(3);
  Box<3> box;
  std::vector<Vec<3>> pos;
  std::vector<double> h;
  for (int i = 0; i < 4096; ++i) {
    pos.push_back(test_util::random_point(rng, box));
    h.push_back(0.05);
  }
  NeighbourTree<3> tree;
  tree.build(pos, h, box);
  // Consecutive particles in tree order are close: mean step far below the random-pair mean (~0.66).
  double step = 0.0;
  const auto& perm = tree.permutation();
  for (std::size_t k = 1; k < perm.size(); ++k) step += (pos[perm[k]] - pos[perm[k - 1]]).norm();
  EXPECT_LT(step / (perm.size() - 1), 0.15);
}

// Above NeighbourTree's parallel threshold the build runs its subtrees as tasks: the permutation and
// the tree's shape (seen through the order a query returns its neighbours in, which fixes every
// sum's order) are those of one thread, on a set with coordinate ties (half of it on a grid).
TEST(NeighbourTree, ParallelBuildIsTheSerialOne) {
  std::mt19937_64 rng(11);
  Box<3> box;
  box.periodic.fill(true);
  std::vector<Vec<3>> pos;
  std::vector<double> h;
  for (int i = 0; i < 60000; ++i) {
    Vec<3> x = test_util::random_point(rng, box);
    if (i % 2) x = (x * 32.0).array().floor().matrix() / 32.0;
    pos.push_back(x);
    h.push_back(0.02);
  }
  auto build = [&](int threads) {
    omp_set_num_threads(threads);
    NeighbourTree<3> tree;
    tree.build(pos, h, box);
    std::vector<int> order;
    std::vector<Neighbour<3>> nb;
    for (std::size_t i = 0; i < pos.size(); i += 499) {
      tree.symmetric(pos[i], h[i], 2.0, nb);
      for (const auto& n : nb) order.push_back(n.j);
    }
    return std::pair{tree.permutation(), order};
  };
  const auto one = build(1);
  const auto two = build(2);
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
  EXPECT_GT(one.second.size(), 1000u);
}
