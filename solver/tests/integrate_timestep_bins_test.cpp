// Bin arithmetic of individual timesteps: rounding down, sync points, block length, and the
// per-particle state following reorders and APR id changes.
#include <gtest/gtest.h>

#include "solver/integrate/timestep_bins.hpp"

using namespace aprsph;

TEST(TimestepBins, RoundsDownToAPowerOfTwoOfTheBlock) {
  EXPECT_EQ(bins::bin_for(1.0, 1.0), 0);
  EXPECT_EQ(bins::bin_for(2.0, 1.0), 0);           // never longer than the block
  EXPECT_EQ(bins::bin_for(0.5, 1.0), 1);           // exact powers of two stay exact
  EXPECT_EQ(bins::bin_for(0.49, 1.0), 2);          // rounded down: the step never exceeds dt
  EXPECT_EQ(bins::bin_for(INFINITY, 1.0), 0);
  EXPECT_EQ(bins::bin_for(0.0, 1.0), bins::kMaxBin);
  for (double dt : {0.7, 0.3, 1e-3, 3e-7}) EXPECT_LE(std::ldexp(1.0, -bins::bin_for(dt, 1.0)), dt);
}

TEST(TimestepBins, LongerBinOnlyAtItsSyncPoint) {
  const Tick q = bins::ticks_of(3);  // a quarter of bin 1
  EXPECT_EQ(bins::next_bin(3, 5, q), 5);   // shorter: always
  EXPECT_EQ(bins::next_bin(3, 1, q), 3);   // t = 1/8 of the block is a sync point of bin 3 only
  EXPECT_EQ(bins::next_bin(3, 1, 2 * q), 2);
  EXPECT_EQ(bins::next_bin(3, 1, 4 * q), 1);
  EXPECT_EQ(bins::next_bin(3, 0, 0), 0);
}

TEST(TimestepBins, NewParticleBinIsAlignedWithItsStart) {
  const Tick q = bins::ticks_of(2);  // a quarter of the block
  EXPECT_EQ(bins::new_particle_bin(0, 1, 0), 1);       // the deepest bin in use
  EXPECT_EQ(bins::new_particle_bin(3, 1, 2 * q), 3);   // or its criterion's, if deeper
  // Created at 3/4 of the block: bin 1 would end past the block end, bin 2 ends at it.
  EXPECT_EQ(bins::new_particle_bin(0, 1, 3 * q), 2);
  EXPECT_LE(3 * q + bins::ticks_of(bins::new_particle_bin(0, 1, 3 * q)), bins::kBlockTicks);
}

TEST(TimestepBins, BlockIsShortestStepTimesAPowerOfTwo) {
  EXPECT_DOUBLE_EQ(bins::block_length(0.1, INFINITY), std::ldexp(0.1, bins::kMaxBin));  // no limit wanted
  EXPECT_DOUBLE_EQ(bins::block_length(0.1, 0.15), 0.1);  // uniform problem: one bin, the global step
  EXPECT_DOUBLE_EQ(bins::block_length(0.1, 0.45), 0.4);
  EXPECT_DOUBLE_EQ(bins::block_length(0.1, 0.1), 0.1);
  // The shortest particle gets exactly its own dt at the deepest bin.
  const double block = bins::block_length(0.1, 0.45);
  EXPECT_EQ(std::ldexp(block, -bins::bin_for(0.1, block)), 0.1);
}

TEST(TimestepState, FollowsReorderAndRemapsById) {
  // Individual steps keep every array; global steps only bin and dt_wanted, the rest stays empty.
  for (const bool individual : {true, false}) {
    TimestepState s;
    s.individual = individual;
    s.resize(3);
    EXPECT_EQ(s.t_begin.size(), individual ? 3u : 0u);
    EXPECT_EQ(s.rho_last.size(), individual ? 3u : 0u);
    for (int i = 0; i < 3; ++i) {
      s.bin[i] = static_cast<std::int8_t>(i);
      s.dt_wanted[i] = 10.0 + i;
      if (individual) s.h_last[i] = 20.0 + i;
    }
    s.reorder(std::vector<std::size_t>{2, 0, 1});
    EXPECT_EQ(s.bin[0], 2);
    EXPECT_EQ(s.dt_wanted[1], 10.0);
    if (individual) {
      EXPECT_EQ(s.h_last[0], 22.0);
    }
    const std::vector<std::uint64_t> before{7, 8, 9}, after{8, 42, 7};
    const auto fresh = s.remap(before, after);
    ASSERT_EQ(fresh.size(), 1u);
    EXPECT_EQ(fresh[0], 1);
    EXPECT_EQ(s.bin[0], 0);  // id 8 was entry 1 = old bin 0
    EXPECT_EQ(s.bin[2], 2);  // id 7
    EXPECT_EQ(s.dt_wanted[2], 12.0);
    EXPECT_EQ(s.individual, individual);
    EXPECT_EQ(s.length.size(), individual ? 3u : 0u);
    if (individual) {
      EXPECT_EQ(s.h_last[2], 22.0);
    }
  }
}

TEST(TimestepState, RemapWalksKeptParticlesInOrder) {
  // The fast walk (kept particles in order, new ids above every old one) and the hash map (any
  // other list) give the same answer.
  TimestepState s;
  s.resize(4);
  for (int i = 0; i < 4; ++i) s.dt_wanted[i] = 10.0 + i;
  TimestepState t = s;
  const std::vector<std::uint64_t> before{7, 8, 9, 3};
  auto fresh = s.remap(before, std::vector<std::uint64_t>{7, 9, 3, 50});  // 8 removed, 50 new
  ASSERT_EQ(fresh, std::vector<int>{3});
  EXPECT_EQ(s.dt_wanted[0], 10.0);
  EXPECT_EQ(s.dt_wanted[1], 12.0);
  EXPECT_EQ(s.dt_wanted[2], 13.0);
  // A new id below the newest old one (5) and a kept one out of order (3 before 9): the map.
  fresh = t.remap(before, std::vector<std::uint64_t>{3, 5, 9, 7});
  ASSERT_EQ(fresh, std::vector<int>{1});
  EXPECT_EQ(t.dt_wanted[0], 13.0);
  EXPECT_EQ(t.dt_wanted[2], 12.0);
  EXPECT_EQ(t.dt_wanted[3], 10.0);
}
