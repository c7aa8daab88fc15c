// The timestep limiter: bins within a factor of the neighbours', sleepers woken with the partial
// kick that makes their state what a step of the new length would have given.
#include <gtest/gtest.h>

#include "solver/integrate/timestep_limiter.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

TEST(TimestepLimiter, DeepensStartersAndWakesSleepersNearADeepBin) {
  ParticleSet<1> p;
  Box<1> box;
  box.periodic = {true};
  test_util::fill_lattice(p, box, 64, 1.0, 1.2, 1.0);
  NeighbourTree<1> tree;
  tree.build(p.pos, p.h, box);  // queries return particle indices (no relabelling)
  const int n = static_cast<int>(p.size());
  std::vector<int> bin(n, 0);
  std::vector<char> is_starting(n, 0);
  std::vector<int> starting;
  // Particle 32 starts on bin 8; particles 20..31 start too (tentatively on bin 0).
  for (int i = 20; i <= 32; ++i) {
    starting.push_back(i);
    is_starting[i] = 1;
  }
  bin[32] = 8;
  std::vector<int> wake;
  const int passes = limit_bins_to_fixpoint(p, tree, 3.0, starting, is_starting, 2, bin, wake);
  EXPECT_GE(passes, 2);  // the deep bin propagates through the starters: 6 next to it, then 4, 2
  const double reach = 3.0 * 1.2;  // support x h in lattice spacings
  for (int i = 29; i < 32; ++i) EXPECT_EQ(bin[i], 6) << i;
  for (int i = 20; i < 32; ++i)
    for (int k = i + 1; k <= 32; ++k)
      if (k - i < reach) {
        EXPECT_LE(std::abs(bin[i] - bin[k]), 2) << i << " " << k;
      }
  for (int j = 33; j < n; ++j) EXPECT_EQ(wake[j], j - 32 < reach ? 6 : -1) << j;  // sleepers on the other side
}

TEST(TimestepLimiter, WakeUpGivesTheStateOfTheShorterStep) {
  // Constant acceleration: a step of length L started at t_b has v = v0 + a L/2 and x = x0 + v t.
  ParticleSet<1> p;
  p.append(Vec<1>(0.0), Vec<1>(1.0), 1.0, 0.1, 1.0);
  p.acc[0] = Vec<1>(2.0);
  p.dudt[0] = 3.0;
  TimestepState st;
  st.resize(1);
  const double tick = 1.0 / static_cast<double>(bins::kBlockTicks);
  st.bin[0] = 0;
  st.t_begin[0] = 0;
  st.length[0] = bins::kBlockTicks;
  // Opening kick with the long step, then a drift to t = 3/8.
  p.vel[0] += 0.5 * 1.0 * p.acc[0];
  p.u[0] += 0.5 * p.dudt[0];
  const Tick now = 3 * bins::ticks_of(3);
  p.pos[0] += static_cast<double>(now) * tick * p.vel[0];
  wake_particle(p, st, 0, 2, now, tick, true);
  // Bin 2 after 3/8: the step now ends at 1/2, i.e. it is a step of length 1/2 from 0.
  EXPECT_EQ(st.t_end(0), bins::kBlockTicks / 2);
  EXPECT_EQ(st.bin[0], 2);
  const double v_half = 1.0 + 0.5 * 0.5 * 2.0;
  EXPECT_NEAR(p.vel[0][0], v_half, 1e-15);
  EXPECT_NEAR(p.pos[0][0], 0.375 * v_half, 1e-15);
  EXPECT_NEAR(p.u[0], 1.0 + 0.25 * 3.0, 1e-15);
}

TEST(TimestepLimiter, WorklistReachesTheFixedPointOfFullPasses) {
  // Random bins on a 2D lattice, half the particles starting: re-checking only the neighbours of
  // changed particles gives the bins and wake-ups of repeating full passes until nothing changes.
  ParticleSet<2> p;
  Box<2> box;
  box.periodic = {true, true};
  test_util::fill_lattice(p, box, 24, 1.0, 1.2, 1.0);
  NeighbourTree<2> tree;
  tree.build(p.pos, p.h, box);
  const int n = static_cast<int>(p.size());
  std::vector<int> bin(n);
  std::vector<char> is_starting(n, 0);
  std::vector<int> starting;
  for (int i = 0; i < n; ++i) {
    bin[i] = (i * 7919) % 13 == 0 ? 9 : (i * 31) % 3;
    if ((i * 104729) % 2 == 0) {
      is_starting[i] = 1;
      starting.push_back(i);
    }
  }
  std::vector<int> bin_full = bin, bin_list = bin, wake_full, wake_list;
  int full_passes = 0;
  while (!limit_bins(p, tree, 2.0, starting, is_starting, 1, bin_full, wake_full).empty()) ++full_passes;
  const int passes = limit_bins_to_fixpoint(p, tree, 2.0, starting, is_starting, 1, bin_list, wake_list);
  EXPECT_GE(full_passes, 2);  // the case propagates
  EXPECT_EQ(passes, full_passes);
  EXPECT_EQ(bin_list, bin_full);
  EXPECT_EQ(wake_list, wake_full);
  EXPECT_NE(bin_list, bin);
}
