// Tests of the full APR update: a region sweeping through a periodic box for 1000 split-merge cycles,
// and the active-particle hook.
#include <gtest/gtest.h>

#include <random>

#include "solver/apr/apr_relax.hpp"
#include "solver/apr/apr_split.hpp"
#include "solver/apr/apr_update.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

template <int D>
ParticleSet<D> periodic_scene(int n, unsigned seed, const Box<D>& box) {
  ParticleSet<D> p;
  test_util::fill_lattice(p, box, n, 1.0, 1.2, 1.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) p.pos[i][k] += 0.2 * u(rng) / n, p.vel[i][k] = u(rng);
    box.wrap(p.pos[i]);
    p.u[i] = 1.5 + u(rng);
  }
  return p;
}

template <int D>
void sweep(int n, int levels, double buffer) {
  Box<D> box;
  box.periodic.fill(true);
  auto p = periodic_scene<D>(n, 99, box);
  AprConfig<D> cfg;
  AprRegion<D> r;
  r.kind = RegionKind::moving;
  r.centre = Vec<D>::Constant(0.3);
  r.velocity = Vec<D>::Constant(0.0137);  // several box crossings in 1000 updates
  r.velocity[0] = 0.0311;
  r.inner_radius = 0.1;
  r.shell_width = 0.08;
  r.levels = levels;
  cfg.regions.push_back(r);
  cfg.buffer = buffer;
  const AprTotals a = apr_totals(p);
  long splits = 0, merges = 0;
  for (int s = 0; s < 1000; ++s) {
    const AprLedger l = apr_update(p, box, cfg, static_cast<double>(s));
    splits += l.splits;
    merges += l.merges;
  }
  const AprTotals b = apr_totals(p);
  EXPECT_GT(splits, 1000);
  EXPECT_GT(merges, 1000);
  // Each split or merge is exact to a few eps; 1e-10 leaves room for ~1e5 operations of round-off.
  EXPECT_LE(std::abs(b.mass - a.mass), 1e-10 * a.mass);
  for (int k = 0; k < D; ++k) EXPECT_LE(std::abs(b.momentum[k] - a.momentum[k]), 1e-10 * a.momentum_scale);
  EXPECT_LE(std::abs(b.energy() - a.energy()), 1e-10 * a.energy());
  // The kinetic energy moved into heat is real (so the energy check is not trivial).
  EXPECT_LT(b.kinetic, a.kinetic);
  // The refined set stays bounded: the region's volume, not the history, sets the count.
  EXPECT_LT(p.size(), static_cast<std::size_t>(std::pow(n, D)) * (1u << levels));
}

}  // namespace

TEST(AprSweep, ThousandCyclesDriftBelow1e10In3D) { sweep<3>(12, 2, 0.0); }
TEST(AprSweep, ThousandCyclesDriftBelow1e10In2DWithBuffer) { sweep<2>(32, 3, 0.02); }
TEST(AprSweep, ThousandCyclesDriftBelow1e10In1D) { sweep<1>(200, 3, 0.0); }

TEST(AprUpdate, ActiveListRestrictsSplitting) {
  Box<2> box;
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 10, 1.0, 1.2, 1.0);
  AprConfig<2> cfg;
  AprRegion<2> r;
  r.centre = Vec<2>(0.5, 0.5);
  r.inner_radius = 5.0;
  cfg.regions.push_back(r);
  const std::vector<int> active{3, 17, 42};
  const AprLedger l = apr_update(p, box, cfg, 0.0, static_cast<const NeighbourTree<2>*>(nullptr), &active);
  EXPECT_EQ(l.splits, 3);
  EXPECT_EQ(p.size(), 103u);
  for (std::size_t i = 0; i < 100; ++i)
    EXPECT_EQ(p.level[i], (i == 3 || i == 17 || i == 42) ? 1 : 0);
}

// The h ramp: a fine particle at the zone boundary gets h_scale 2 (the coarse level's h), one deeper
// than the ramp width gets 1, coarse particles 1; in between it falls monotonically with depth.
namespace {
// A 1D lattice of 256 with the zone |x - 0.5| < inner (and `levels` - 1 shells of 0.1 beyond)
// after one update with h_ramp 4 and `boost`.
ParticleSet<1> ramped_lattice(double boost, int levels = 1, double inner = 0.25) {
  Box<1> box;
  box.periodic = {true};
  ParticleSet<1> p;
  test_util::fill_lattice(p, box, 256, 1.0, 1.0, 1.0);
  AprConfig<1> cfg;
  AprRegion<1> r;
  r.centre = Vec<1>(0.5);
  r.inner_radius = inner;
  r.shell_width = 0.1;
  r.levels = levels;
  cfg.regions.push_back(r);
  cfg.max_level = levels;
  cfg.split_nn_factor = 0.5;
  cfg.split_h_factor = 1.0;
  cfg.h_ramp = 4.0;
  cfg.h_boost = boost;
  apr_update(p, box, cfg, 0.0);
  return p;
}
}  // namespace

TEST(AprUpdate, HRampScalesWithDepthInsideTheZone) {
  const ParticleSet<1> p = ramped_lattice(1.0);
  const double w = 4.0 * (1.0 / 256) * 2.0;  // ramp width: 4 coarse h, coarse h = 2 child h
  double last = 3.0;
  std::vector<std::pair<double, double>> inside;  // (depth, scale) of the fine particles
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double depth = 0.25 - std::abs(p.pos[i][0] - 0.5);
    if (p.level[i] == 0) {
      EXPECT_EQ(p.h_scale[i], 1.0);
    } else {
      inside.emplace_back(depth, p.h_scale[i]);
    }
  }
  std::sort(inside.begin(), inside.end());
  ASSERT_FALSE(inside.empty());
  EXPECT_GT(inside.front().second, 1.9);  // within half a child spacing of the boundary
  for (const auto& [depth, s] : inside) {
    EXPECT_LE(s, last + 1e-12);
    last = s;
    if (depth > w * 1.01) {
      EXPECT_EQ(s, 1.0);
    }
  }
}

// The boost (AprConfig::h_boost): fine particles at the boundary get 2 b^d, coarse particles just
// outside b^d, both back to 1 beyond the ramp width, so h stays continuous across the boundary.
TEST(AprUpdate, HBoostRaisesBothSidesOfTheBoundary) {
  const ParticleSet<1> p = ramped_lattice(1.2);
  const double w = 4.0 * (1.0 / 256);  // the coarse side's width: 4 coarse h
  double fine_max = 0.0, coarse_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = std::abs(p.pos[i][0] - 0.5) - 0.25;  // > 0 outside
    if (p.level[i] == 1) fine_max = std::max(fine_max, p.h_scale[i]);
    if (p.level[i] == 0) {
      coarse_max = std::max(coarse_max, p.h_scale[i]);
      EXPECT_GE(p.h_scale[i], 1.0);
      if (d > 1.01 * w) {
        EXPECT_EQ(p.h_scale[i], 1.0);
      }
    }
  }
  EXPECT_GT(fine_max, 2.0 * 1.2 * 0.95);
  EXPECT_LE(fine_max, 2.0 * 1.2 + 1e-12);
  EXPECT_GT(coarse_max, 1.2 * 0.95);  // the nearest coarse particle is half a spacing out
  EXPECT_LE(coarse_max, 1.2 + 1e-12);
}

// Zones with nested shells keep h_scale 1 (the ramp was unstable there; see set_h_scale).
TEST(AprUpdate, HRampIsOffInNestedShells) {
  const ParticleSet<1> p = ramped_lattice(1.0, 2, 0.1);
  long fine = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.h_scale[i], 1.0);
    fine += p.level[i] > 0;
  }
  EXPECT_GT(fine, 0);
}

// Child relaxation (apr_relax.hpp): pairs keep their centre of mass exactly; no child moves more
// than a quarter of its pair's separation; children that see a resolved gradient stay put.
TEST(AprRelax, KeepsCentresCapsMovesAndSparesResolvedGradients) {
  Box<2> box;
  box.periodic = {true, true};
  auto scene = [&](double jump) {
    ParticleSet<2> p;
    test_util::fill_lattice(p, box, 32, 1.0, 1.0, 1.0);
    for (std::size_t i = 0; i < p.size(); ++i)  // a density jump at x = 0.5: lighter particles right
      if (p.pos[i][0] > 0.5) p.mass[i] /= jump;
    p.enable_apr();
    return p;
  };
  auto relax = [&](ParticleSet<2>& p, double limit) {
    AprConfig<2> cfg;
    AprRegion<2> r;
    r.centre = Vec<2>(0.5, 0.5);
    r.inner_radius = 0.2;
    cfg.regions.push_back(r);
    cfg.split_nn_factor = 0.5;
    cfg.split_h_factor = 1.0;
    cfg.relax_iterations = 50;
    cfg.relax_factor = 1.0;
    cfg.relax_gradient_limit = limit;
    std::vector<std::array<std::size_t, 2>> leaves;
    const AprZones<2> zones(cfg, box, std::vector<Vec<2>>{r.centre});
    split_particles<2>(p, box, zones, cfg, nullptr, nullptr, &leaves);
    std::vector<Vec<2>> before;
    for (const auto& [a, b] : leaves) before.push_back(0.5 * (p.pos[a] + p.pos[b]));
    std::vector<double> sep;
    for (const auto& [a, b] : leaves) sep.push_back((p.pos[a] - p.pos[b]).norm());
    std::vector<Vec<2>> placed;
    for (const auto& [a, b] : leaves) placed.push_back(p.pos[a]);
    relax_children(p, box, cfg, leaves);
    double moved_max = 0.0, ratio_max = 0.0;  // moved_max: children within 1.5 h of the jump
    for (std::size_t k = 0; k < leaves.size(); ++k) {
      const auto [a, b] = leaves[k];
      EXPECT_NEAR((0.5 * (p.pos[a] + p.pos[b]) - before[k]).norm(), 0.0, 1e-15);
      const double moved = (p.pos[a] - placed[k]).norm();
      if (std::abs(placed[k][0] - 0.5) < 1.5 * p.h[a]) moved_max = std::max(moved_max, moved);
      ratio_max = std::max(ratio_max, moved / sep[k]);
    }
    EXPECT_LE(ratio_max, 0.25 + 1e-12);
    return moved_max;
  };
  ParticleSet<2> a = scene(4.0), b = scene(4.0);
  // Without a limit the jump pulls the children next to it; with the limit they stay put.
  const double free_move = relax(a, 1e30);
  const double limited_move = relax(b, 0.1);
  EXPECT_GT(free_move, 0.1 * (1.0 / 32) * 0.5);
  EXPECT_EQ(limited_move, 0.0);
}
