// Tests of APR merging: merging everything back, the energy-conserving option, merged h, the spin
// ledger and the angular-momentum-exact option, and the hysteresis buffer.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "solver/apr/apr_merge.hpp"
#include "solver/apr/apr_update.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// A jittered 3D lattice with random masses, velocities and energies in the open unit box.
ParticleSet<3> scene(int n, unsigned seed) {
  ParticleSet<3> p;
  Box<3> box;
  test_util::fill_lattice(p, box, n, 1.0, 1.2, 1.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.pos[i] += Vec<3>(u(rng), u(rng), u(rng)) * 0.2 / n;
    p.vel[i] = Vec<3>(u(rng), u(rng), u(rng));
    p.mass[i] *= 1.0 + 0.5 * u(rng);
    p.u[i] = 1.5 + u(rng);
  }
  return p;
}

AprConfig<3> one_region(const Vec<3>& c, double radius, int levels) {
  AprConfig<3> cfg;
  AprRegion<3> r;
  r.centre = c;
  r.inner_radius = radius;
  r.shell_width = 0.1;
  r.levels = levels;
  cfg.regions.push_back(r);
  return cfg;
}

// Splits every particle, gives the children fresh random velocities (as hydro would after a while,
// so merged pairs are no longer siblings moving together), then moves the zone away and updates
// until nothing merges. Returns the totals before merging and after, and the summed ledger.
struct MergeBack {
  AprTotals before, after;
  AprLedgerSeries series;
  std::size_t n_start = 0, n_end = 0;
};

MergeBack merge_back(AprConfig<3> cfg, unsigned seed) {
  MergeBack r;
  Box<3> box;
  auto p = scene(8, seed);
  r.n_start = p.size();
  cfg.regions[0].centre = Vec<3>::Constant(0.5);
  cfg.regions[0].inner_radius = 10.0;
  apr_update(p, box, cfg, 0.0);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : p.vel) v += 0.3 * Vec<3>(u(rng), u(rng), u(rng));
  r.before = apr_totals(p);
  cfg.regions[0].centre = Vec<3>::Constant(100.0);
  for (int pass = 0; pass < 50; ++pass) {
    const AprLedger l = apr_update(p, box, cfg, 1.0 + pass);
    r.series.add(l);
    if (l.merges == 0 && l.deferred == 0) break;
  }
  r.after = apr_totals(p);
  r.n_end = p.size();
  return r;
}

double rel(double a, double b, double scale) { return std::abs(a - b) / scale; }

}  // namespace

TEST(AprMerge, MovingZoneAwayMergesAllBackConservingEnergy) {
  const auto r = merge_back(one_region(Vec<3>::Zero(), 1.0, 1), 3);
  EXPECT_EQ(r.n_end, r.n_start);
  EXPECT_EQ(r.series.totals().n_level[0], static_cast<long>(r.n_start));
  EXPECT_LE(rel(r.after.mass, r.before.mass, r.before.mass), 4 * kEps);
  for (int k = 0; k < 3; ++k) EXPECT_LE(rel(r.after.momentum[k], r.before.momentum[k], r.before.momentum_scale), 1e-14);
  // Kinetic energy did go into heat: the split is undone, but not the energy bookkeeping.
  EXPECT_LT(r.after.kinetic, r.before.kinetic * (1 - 1e-3));
  // 512 merges of round-off each: tens of eps of the total.
  EXPECT_LE(rel(r.after.energy(), r.before.energy(), r.before.energy()), 64 * kEps);
  EXPECT_NEAR(r.series.totals().d_energy(), r.after.energy() - r.before.energy(), 64 * kEps * r.before.energy());
}

TEST(AprMerge, WithoutEnergyConservingMergeEnergyIsLost) {
  auto cfg = one_region(Vec<3>::Zero(), 1.0, 1);
  cfg.energy_conserving_merge = false;
  const auto r = merge_back(cfg, 3);
  EXPECT_EQ(r.n_end, r.n_start);
  EXPECT_EQ(r.after.thermal, r.after.thermal);
  // The averaged kinetic energy mu/2 |v1 - v2|^2 is simply gone: far above round-off.
  EXPECT_LT(r.after.energy(), r.before.energy() * (1 - 1e-3));
  EXPECT_LE(rel(r.after.thermal, r.before.thermal, r.before.thermal), 64 * kEps);
}

TEST(AprMerge, MergedParticleHasSummedMassAndScaledH) {
  ParticleSet<2> p;
  p.enable_apr();
  const std::size_t a = p.append(Vec<2>(0.50, 0.5), Vec<2>(1, 0), 0.25, 0.04, 1.0);
  const std::size_t b = p.append(Vec<2>(0.52, 0.5), Vec<2>(-1, 0), 0.75, 0.06, 2.0);
  p.level[a] = p.level[b] = 1;
  AprConfig<2> cfg;
  AprRegion<2> r;
  r.centre = Vec<2>(5.0, 5.0);
  cfg.regions.push_back(r);
  Box<2> box;
  const ParticleId first_fresh = p.ids.next;
  const AprLedger l = apr_update(p, box, cfg, 0.0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(l.merges, 1);
  EXPECT_EQ(p.mass[0], 1.0);
  EXPECT_EQ(p.level[0], 0);
  EXPECT_EQ(p.h[0], 0.5 * (0.04 + 0.06) * std::sqrt(2.0));  // (h1 + h2)/2 2^(1/D)
  EXPECT_NEAR(p.pos[0][0], 0.515, 4 * kEps);                 // centre of mass
  EXPECT_NEAR(p.vel[0][0], -0.5, 4 * kEps);                  // momentum / mass
  // u = mass-weighted mean + mu/2 |dv|^2 / M with mu = 3/16: 1.75 + 0.375.
  EXPECT_NEAR(p.u[0], 1.75 + 0.5 * 0.1875 * 4.0, 8 * kEps);
  EXPECT_GE(p.id[0], first_fresh);
  EXPECT_EQ(p.parent_id[0], 1u);
}

TEST(AprMerge, PairsEveryParticleOnceFromTheKdTree) {
  auto p = scene(6, 9);
  std::vector<int> idx(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) idx[i] = static_cast<int>(i);
  const auto pairs = merge_pairs<3>(p.pos, idx);
  std::vector<int> seen(p.size(), 0);
  for (const auto& pr : pairs) ++seen[pr[0]], ++seen[pr[1]];
  for (int s : seen) EXPECT_LE(s, 1);
  EXPECT_GE(pairs.size(), p.size() * 4 / 10);  // CoM bisection leaves few singletons
  // Pairs are near neighbours: no pair is further apart than a few lattice spacings.
  for (const auto& pr : pairs) EXPECT_LT((p.pos[pr[0]] - p.pos[pr[1]]).norm(), 3.0 / 6);
}

TEST(AprMerge, SpinLossIsReported) {
  const auto r = merge_back(one_region(Vec<3>::Zero(), 1.0, 1), 4);
  const auto& t = r.series.totals();
  double spin = 0.0;
  for (int k = 0; k < 3; ++k) {
    // Angular momentum about the origin changes by exactly minus the pairs' internal spin.
    const double dl = r.after.angular_momentum[k] - r.before.angular_momentum[k];
    EXPECT_NEAR(dl, -t.spin_merged[k], 1e-13 * r.before.angular_scale);
    EXPECT_NEAR(t.d_angular_momentum[k], dl, 1e-13 * r.before.angular_scale);
    spin += std::abs(t.spin_merged[k]);
  }
  EXPECT_GT(spin, 1e-6 * r.before.angular_scale);  // a loss far above round-off, and it is seen
}

TEST(AprMerge, RedistributeKeepsAngularMomentumExact) {
  auto cfg = one_region(Vec<3>::Zero(), 1.0, 1);
  cfg.angular_mode = AngularMode::redistribute;
  const auto r = merge_back(cfg, 4);
  EXPECT_EQ(r.n_end, r.n_start);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(rel(r.after.angular_momentum[k], r.before.angular_momentum[k], r.before.angular_scale), 1e-13);
    EXPECT_LE(rel(r.after.momentum[k], r.before.momentum[k], r.before.momentum_scale), 1e-13);
  }
  EXPECT_LE(rel(r.after.energy(), r.before.energy(), r.before.energy()), 1e-13);
  double spin = 0.0;
  for (double s : r.series.totals().spin_merged) spin += std::abs(s);
  EXPECT_GT(spin, 1e-6 * r.before.angular_scale);  // there was spin to keep
}

TEST(AprMerge, BufferStopsMergingAtTheBoundary) {
  // Children just inside the zone; nudge the zone so they sit slightly outside it.
  auto run = [](double buffer) {
    auto p = scene(10, 6);
    Box<3> box;
    auto cfg = one_region(Vec<3>::Constant(0.5), 0.3, 1);
    cfg.buffer = buffer;
    apr_update(p, box, cfg, 0.0);
    cfg.regions[0].centre[0] += 0.03;
    return apr_update(p, box, cfg, 1.0).merges;
  };
  EXPECT_GT(run(0.0), 0);
  EXPECT_EQ(run(0.05), 0);
}

TEST(AprMerge, TenLevelsMergeBackToTheOriginalCount) {
  ParticleSet<3> p;
  Box<3> box;
  for (int k = 0; k < 4; ++k) p.append(Vec<3>(0.3 + 0.1 * k, 0.5, 0.5), Vec<3>(k, 1, 0), 0.75, 0.05, 1.0 + k);
  auto cfg = one_region(Vec<3>::Constant(0.5), 10.0, 10);
  cfg.regions[0].shell_width = 1.0;
  apr_update(p, box, cfg, 0.0);
  ASSERT_EQ(p.size(), 4096u);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : p.vel) v += 0.1 * Vec<3>(u(rng), u(rng), u(rng));
  const AprTotals a = apr_totals(p);
  cfg.regions[0].centre = Vec<3>::Constant(100.0);
  for (int pass = 0; pass < 20 && p.size() > 4; ++pass) apr_update(p, box, cfg, 1.0);
  ASSERT_EQ(p.size(), 4u);
  const AprTotals b = apr_totals(p);
  EXPECT_EQ(b.mass, a.mass);  // sums of m(0)/2^l are exact in binary
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(p.level[i], 0);
  EXPECT_LE(rel(b.energy(), a.energy(), a.energy()), 1e-13);
  for (int k = 0; k < 3; ++k) EXPECT_LE(rel(b.momentum[k], a.momentum[k], a.momentum_scale), 1e-14);
}

// Two level-1 particles far apart (as when only a sparse set of synchronised particles are merge
// candidates) are not merged onto their centre of mass; close ones are.
TEST(AprMerge, DistantPairsAreNotMerged) {
  auto run = [](double separation) {
    ParticleSet<1> p(true);
    Box<1> box;
    box.periodic = {true};
    for (double x : {0.5 - 0.5 * separation, 0.5 + 0.5 * separation}) {
      p.append(Vec<1>(x), Vec<1>::Zero(), 0.01, 0.02, 1.0);
      p.level.back() = 1;
    }
    AprConfig<1> cfg;  // no region: every level-1 particle belongs at level 0
    cfg.max_level = 1;
    std::vector<char> candidate(p.size(), 1), drop(p.size(), 0);
    AprLedger ledger;
    const std::vector<Vec<1>> centres;
    merge_particles(p, box, AprZones<1>(cfg, box, centres), cfg, candidate, drop, ledger);
    return std::make_pair(ledger.merges, ledger.deferred);
  };
  EXPECT_EQ(run(0.02), std::make_pair(1L, 0L));  // 1 h apart: neighbours
  EXPECT_EQ(run(0.2), std::make_pair(0L, 1L));   // 10 h apart
}

// Neighbours on both sides of a periodic edge are paired: positions are unwrapped about the zone
// centre before the bisection. In wrapped coordinates the four candidates 0.002, 0.4, 0.404,
// 0.998 were split in the middle, giving the pairs (0.002, 0.4) and (0.404, 0.998), both too far
// apart to merge.
TEST(AprMerge, PairsAcrossAPeriodicEdge) {
  ParticleSet<1> p(true);
  Box<1> box;
  box.periodic = {true};
  for (double x : {0.998, 0.002, 0.4, 0.404}) {
    p.append(Vec<1>(x), Vec<1>::Zero(), 0.01, 0.01, 1.0);
    p.level.back() = 1;
  }
  AprConfig<1> cfg;
  AprRegion<1> r;
  r.centre = Vec<1>(0.7);
  r.inner_radius = 0.05;
  r.levels = 1;
  cfg.regions.push_back(r);
  cfg.max_level = 1;
  std::vector<char> candidate(p.size(), 1), drop(p.size(), 0);
  AprLedger ledger;
  const std::vector<Vec<1>> centres{Vec<1>(0.7)};
  merge_particles(p, box, AprZones<1>(cfg, box, centres), cfg, candidate, drop, ledger);
  EXPECT_EQ(ledger.merges, 2);
  EXPECT_EQ(ledger.deferred, 0);
  // The pair across the edge merged at its centre of mass, x = 0 (wrapped into the box).
  bool at_edge = false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!drop[i] && p.level[i] == 0) at_edge |= std::min(p.pos[i][0], 1.0 - p.pos[i][0]) < 1e-12;
  EXPECT_TRUE(at_edge);
}

// Siblings merge with each other first (AprConfig::merge_siblings). Two parents' children lie
// across each other: A's pair at x = 0.50 and B's at x = 0.51, each split along y by 0.02, so the
// kd-tree (longest axis y) pairs A1 with B1 and A2 with B2. Each pair moves with its own
// velocity, so merging non-siblings turns kinetic energy into heat and puts the merged particles
// between the parents; merging siblings gives back the parents, heat-free.
TEST(AprMerge, SiblingsMergeFirst) {
  auto run = [](bool siblings) {
    ParticleSet<2> p(true);
    Box<2> box;
    box.periodic = {true, true};
    const std::array<double, 2> xs{0.50, 0.51}, vs{1.0, -1.0};
    const std::array<ParticleId, 2> parents{1, 2};
    for (int k = 0; k < 2; ++k)
      for (double dy : {-0.01, 0.01}) {
        p.append(Vec<2>(xs[k], 0.5 + dy), Vec<2>(vs[k], 0.0), 0.01, 0.02, 1.0);
        p.level.back() = 1;
        p.parent_id.back() = parents[k];
        p.id.back() = p.ids.take();
      }
    AprConfig<2> cfg;  // no region: every level-1 particle belongs at level 0
    cfg.max_level = 1;
    cfg.merge_siblings = siblings;
    std::vector<char> candidate(p.size(), 1), drop(p.size(), 0);
    AprLedger ledger;
    const AprTotals before = apr_totals(p);
    merge_particles(p, box, AprZones<2>(cfg, box, {}), cfg, candidate, drop, ledger);
    std::vector<Vec<2>> merged;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!drop[i]) merged.push_back(p.pos[i]);
    p.remove_if(drop);
    return std::make_tuple(ledger.merges, merged, before.kinetic - apr_totals(p).kinetic);
  };
  const auto [n_tree, x_tree, heat_tree] = run(false);
  const auto [n_sib, x_sib, heat_sib] = run(true);
  EXPECT_EQ(n_tree, 2);
  EXPECT_EQ(n_sib, 2);
  EXPECT_GT(heat_tree, 1e-3);  // non-siblings: (0.01/2) * 2^2 / 2 per pair, 0.01 in all
  EXPECT_NEAR(heat_sib, 0.0, 1e-15);
  for (const auto& x : x_tree) EXPECT_NEAR(x[0], 0.505, 1e-12);  // between the parents
  ASSERT_EQ(x_sib.size(), 2u);
  for (const auto& x : x_sib) {
    EXPECT_NEAR(x[1], 0.5, 1e-12);  // on the parents
    EXPECT_TRUE(std::abs(x[0] - 0.50) < 1e-12 || std::abs(x[0] - 0.51) < 1e-12);
  }
}

// Siblings that have drifted apart (here 10 h) are left to the kd-tree, which pairs each with
// the non-sibling next to it; without that they would wait for each other for ever.
TEST(AprMerge, DistantSiblingsGoToTheTree) {
  ParticleSet<1> p(true);
  Box<1> box;
  box.periodic = {true};
  // Parent 1's children at 0.30 and 0.50; parentless neighbours at 0.31 and 0.51.
  for (const auto& [x, parent] : std::vector<std::pair<double, ParticleId>>{{0.30, 1}, {0.50, 1}, {0.31, 0}, {0.51, 0}}) {
    p.append(Vec<1>(x), Vec<1>::Zero(), 0.01, 0.02, 1.0);
    p.level.back() = 1;
    p.parent_id.back() = parent;
  }
  AprConfig<1> cfg;  // no region: every level-1 particle belongs at level 0
  cfg.max_level = 1;
  std::vector<char> candidate(p.size(), 1), drop(p.size(), 0);
  AprLedger ledger;
  merge_particles(p, box, AprZones<1>(cfg, box, {}), cfg, candidate, drop, ledger);
  EXPECT_EQ(ledger.merges, 2);
  EXPECT_EQ(ledger.deferred, 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!drop[i]) {
      EXPECT_TRUE(std::abs(p.pos[i][0] - 0.305) < 1e-12 || std::abs(p.pos[i][0] - 0.505) < 1e-12);
    }
}
