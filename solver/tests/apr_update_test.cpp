// Tests of the full APR update: a region sweeping through a periodic box for 1000 split-merge cycles,
// and the active-particle hook.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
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
  // The kinetic energy moved into heat is real in 2D and 3D, where pairs of non-siblings (with
  // different velocities) merge, so the energy check is not trivial there. In 1D the tree pairs
  // siblings only, whose velocities are equal here: no heat. (Before the positions were unwrapped
  // about the zone centre, pairs across the periodic edge were non-siblings in 1D too.)
  if (D > 1)
    EXPECT_LT(b.kinetic, a.kinetic);
  else
    EXPECT_NEAR(b.kinetic, a.kinetic, 1e-12 * a.kinetic);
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

// Individual timesteps: a particle that would split waits while a particle it interacts with is in
// mid-step (`asleep`), and splits once that neighbour starts a step too; a sleeper beyond its
// kernel does not hold it back.
TEST(AprUpdate, SplitWaitsForItsSleepingPartners) {
  Box<2> box;
  box.periodic.fill(true);
  ParticleSet<2> p0;
  test_util::fill_lattice(p0, box, 10, 1.0, 1.2, 1.0);
  AprConfig<2> cfg;
  AprRegion<2> r;
  r.centre = Vec<2>(0.5, 0.5);
  r.inner_radius = 5.0;  // every particle is below its target level
  cfg.regions.push_back(r);
  const int i = 44;
  double d_near = INFINITY, d_far = 0.0;
  int near = -1, far = -1;
  for (int j = 0; j < static_cast<int>(p0.size()); ++j) {
    if (j == i) continue;
    const double d = box.separation(p0.pos[i], p0.pos[j]).norm();
    if (d < d_near) d_near = d, near = j;
    if (d > d_far) d_far = d, far = j;
  }
  ASSERT_LT(d_near, p0.h[i]);
  ASSERT_GT(d_far, kernels::support_radius(cfg.kernel) * p0.h[i]);
  auto splits_of_i = [&](int sleeper, bool unsynchronised = false) {
    ParticleSet<2> p = p0;
    NeighbourTree<2> tree;
    tree.build(p.pos, p.h, box);
    p.reorder(tree.permutation());  // as Simulation::rebuild_tree: queries return particle indices
    tree.relabel_identity();
    AprConfig<2> c = cfg;
    c.defects.apr_unsynchronised = unsynchronised;
    std::vector<int> active;
    std::vector<char> asleep(p.size(), 0);
    int at = -1, sl = -1;
    for (int k = 0; k < static_cast<int>(p.size()); ++k) {
      if (p.id[k] == p0.id[i]) at = k;
      if (sleeper >= 0 && p.id[k] == p0.id[sleeper]) sl = k;
    }
    active.push_back(at);
    if (sl >= 0) asleep[sl] = 1;
    long waiting = 0;
    const AprLedger l =
        apr_update(p, box, c, 0.0, &tree, &active, static_cast<const PointMassSet<2>*>(nullptr), &asleep, &waiting);
    EXPECT_EQ(waiting, l.splits == 0 ? 1 : 0);
    return l.splits;
  };
  EXPECT_EQ(splits_of_i(-1), 1);
  EXPECT_EQ(splits_of_i(near), 0);
  EXPECT_EQ(splits_of_i(far), 1);
  EXPECT_EQ(splits_of_i(near, true), 1);  // the test-only defect: no wait
}

// The h ramp: a fine particle at the zone boundary gets h_scale 2 (the coarse level's h), one deeper
// than the ramp width gets 1, coarse particles 1; in between it falls monotonically with depth.
namespace {
// A periodic 1D lattice of n with the zone |x - 0.5| < inner (one level, children 0.5 r_nn apart)
// after one update with the settings `configure` adds.
template <class F>
ParticleSet<1> updated_lattice(int n, double inner, F&& configure) {
  Box<1> box;
  box.periodic = {true};
  ParticleSet<1> p;
  test_util::fill_lattice(p, box, n, 1.0, 1.0, 1.0);
  AprConfig<1> cfg;
  AprRegion<1> r;
  r.centre = Vec<1>(0.5);
  r.inner_radius = inner;
  cfg.regions.push_back(r);
  cfg.split_nn_factor = 0.5;
  cfg.split_h_factor = 1.0;
  configure(cfg);
  apr_update(p, box, cfg, 0.0);
  return p;
}

// A 1D lattice of 256 with the zone |x - 0.5| < inner (and `levels` - 1 shells of 0.1 beyond)
// after one update with h_ramp `ramp` (coarse spacings) and `boost`.
ParticleSet<1> ramped_lattice(double boost, int levels = 1, double inner = 0.25, double ramp = 4.0) {
  return updated_lattice(256, inner, [&](AprConfig<1>& cfg) {
    cfg.regions[0].shell_width = 0.1;
    cfg.regions[0].levels = levels;
    cfg.max_level = levels;
    cfg.h_ramp = ramp;
    cfg.h_boost = boost;
  });
}

// h_scale m (what the h constraint sees, h ~ (s m / rho)^(1/D)) of the particles in x order.
std::vector<double> scaled_masses_in_order(const ParticleSet<1>& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.pos[a][0] < p.pos[b][0]; });
  std::vector<double> sm;
  for (const std::size_t i : order) sm.push_back(p.h_scale[i] * p.mass[i]);
  return sm;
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

// Nested shells (three levels, boundaries 0.3, 0.2 and 0.1 from the centre): s m changes
// smoothly from particle to particle through every boundary, where the level's mass halves
// (unramped, it jumps by 2 there), and particles farther than the ramp from every boundary keep
// s = 1.
TEST(AprUpdate, HRampIsContinuousAcrossNestedShells) {
  const ParticleSet<1> p = ramped_lattice(1.0, 3, 0.1);
  std::vector<long> per_level(4, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    per_level[p.level[i]] += 1;
    const double r = std::abs(p.pos[i][0] - 0.5);
    double nearest = INFINITY;
    for (const double b : {0.1, 0.2, 0.3}) nearest = std::min(nearest, std::abs(r - b));
    if (nearest > 4.0 * 2.0 / 256) {  // beyond the widest ramp, 4 h of level 0
      EXPECT_EQ(p.h_scale[i], 1.0) << "x " << p.pos[i][0];
    }
  }
  for (int l = 0; l <= 3; ++l) EXPECT_GT(per_level[l], 0) << "level " << l;
  const std::vector<double> sm = scaled_masses_in_order(p);
  for (std::size_t k = 1; k < sm.size(); ++k) {
    EXPECT_LT(sm[k] / sm[k - 1], 1.35) << k;
    EXPECT_GT(sm[k] / sm[k - 1], 1.0 / 1.35) << k;
  }
}

// A ramp wider than a shell (40 coarse h against shells of 25.6) ends where the next finer shell
// begins: no particle sees more than its coarser neighbour's mass (s <= 2), so the finer levels
// keep their resolution, and s m stays continuous.
TEST(AprUpdate, HRampEndsAtTheNextShell) {
  const ParticleSet<1> p = ramped_lattice(1.0, 3, 0.1, 40.0);
  double s_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s_max = std::max(s_max, p.h_scale[i]);
  EXPECT_GT(s_max, 1.9);
  EXPECT_LE(s_max, 2.0 + 1e-12);
  const std::vector<double> sm = scaled_masses_in_order(p);
  for (std::size_t k = 1; k < sm.size(); ++k) {
    EXPECT_LT(sm[k] / sm[k - 1], 1.35) << k;
    EXPECT_GT(sm[k] / sm[k - 1], 1.0 / 1.35) << k;
  }
}

namespace {
// Splits the particles of `p` inside the ball of `radius` about the box centre (children 0.5 r_nn
// apart) with the relaxation settings `configure` adds; returns the config and the new pairs.
template <int D, class F>
std::pair<AprConfig<D>, std::vector<std::array<std::size_t, 2>>> split_in_ball(ParticleSet<D>& p, const Box<D>& box,
                                                                               double radius, F&& configure) {
  AprConfig<D> cfg;
  AprRegion<D> r;
  r.centre = Vec<D>::Constant(0.5);
  r.inner_radius = radius;
  cfg.regions.push_back(r);
  cfg.split_nn_factor = 0.5;
  cfg.split_h_factor = 1.0;
  configure(cfg);
  std::vector<std::array<std::size_t, 2>> leaves;
  const AprZones<D> zones(cfg, box, std::vector<Vec<D>>{r.centre});
  split_particles<D>(p, box, zones, cfg, nullptr, nullptr, &leaves);
  return {cfg, leaves};
}
}  // namespace

// Child relaxation (apr_relax.hpp) without the translation: pairs keep their centre of mass
// exactly; no child moves more than a quarter of its pair's separation; children that see a
// resolved gradient stay put.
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
    const auto [cfg, leaves] = split_in_ball<2>(p, box, 0.2, [&](AprConfig<2>& c) {
      c.relax_iterations = 50;
      c.relax_factor = 1.0;
      c.relax_gradient_limit = limit;
      c.relax_translate = false;
    });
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

// restore_centre_and_spin: after it, sum m dx = 0 and sum m dx x v = 0 to round-off; a second
// call changes nothing (the correction is a projection); equal velocities (a singular system) work.
template <int D>
void check_restore(bool equal_velocities) {
  ParticleSet<D> p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::size_t> idx;
  std::vector<Vec<D>> dx;
  for (int i = 0; i < 40; ++i) {
    Vec<D> x, v, d;
    for (int k = 0; k < D; ++k) x[k] = u(rng), v[k] = equal_velocities ? 0.3 : u(rng), d[k] = 1e-3 * u(rng);
    p.append(x, v, 1.0 + 0.5 * u(rng), 0.1, 1.0);
    idx.push_back(static_cast<std::size_t>(i));
    dx.push_back(d);
  }
  restore_centre_and_spin(p, idx, dx);
  Vec<D> centre = Vec<D>::Zero();
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();
  for (std::size_t a = 0; a < idx.size(); ++a) {
    centre += p.mass[a] * dx[a];
    Eigen::Vector3d d3 = Eigen::Vector3d::Zero(), v3 = Eigen::Vector3d::Zero();
    for (int k = 0; k < D; ++k) d3[k] = dx[a][k], v3[k] = p.vel[a][k];
    spin += p.mass[a] * d3.cross(v3);
  }
  EXPECT_LT(centre.norm(), 1e-16);
  if (D > 1) {
    EXPECT_LT(spin.norm(), 1e-16);
  }
  const std::vector<Vec<D>> once = dx;
  restore_centre_and_spin(p, idx, dx);
  for (std::size_t a = 0; a < idx.size(); ++a) EXPECT_LT((dx[a] - once[a]).norm(), 1e-18);
}

TEST(AprRelax, RestoreCentreAndSpinIsAProjection1D) { check_restore<1>(false); }
TEST(AprRelax, RestoreCentreAndSpinIsAProjection2D) { check_restore<2>(false); }
TEST(AprRelax, RestoreCentreAndSpinIsAProjection3D) { check_restore<3>(false); }
TEST(AprRelax, RestoreCentreAndSpinWithEqualVelocities3D) { check_restore<3>(true); }

// The translation in a 3D box of moving gas: the pairs' centres move, while the centre of mass and
// the angular momentum of all the children together stay to round-off.
TEST(AprRelax, TranslationMovesPairsButKeepsCentreAndSpin) {
  Box<3> box;
  box.periodic = {true, true, true};
  ParticleSet<3> p = periodic_scene<3>(10, 3, box);
  p.enable_apr();
  const auto [cfg, leaves] = split_in_ball<3>(p, box, 0.3, [](AprConfig<3>& c) {
    c.relax_iterations = 20;
    c.relax_factor = 0.3;
  });
  ASSERT_GT(leaves.size(), 20u);
  std::vector<Vec<3>> before;
  for (const auto& [a, b] : leaves) before.push_back(p.pos[a]), before.push_back(p.pos[b]);
  relax_children(p, box, cfg, leaves);
  Vec<3> centre = Vec<3>::Zero(), spin = Vec<3>::Zero();
  double centre_moved = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const auto [a, b] = leaves[k];
    const Vec<3> da = box.separation(p.pos[a], before[2 * k]), db = box.separation(p.pos[b], before[2 * k + 1]);
    centre += p.mass[a] * da + p.mass[b] * db;
    spin += p.mass[a] * da.cross(p.vel[a]) + p.mass[b] * db.cross(p.vel[b]);
    centre_moved = std::max(centre_moved, (0.5 * (da + db)).norm());
    scale += p.mass[a] * da.norm() + p.mass[b] * db.norm();
  }
  EXPECT_GT(centre_moved, 1e-4 / 10);  // pairs do translate (a lattice spacing is 0.1)
  EXPECT_LT(centre.norm(), 1e-14 * scale);
  EXPECT_LT(spin.norm(), 1e-14 * scale);
}

// The translation undoes the dipole at a 1D refinement boundary: the kernel density at the h the
// update leaves (the ramp's) is more even with it than with the separation alone.
TEST(AprRelax, TranslationEvensTheBoundaryDipoleIn1D) {
  auto peak = [](bool translate) {
    Box<1> box;
    box.periodic = {true};
    const ParticleSet<1> p = updated_lattice(64, 0.25, [&](AprConfig<1>& cfg) {
      cfg.h_ramp = 8.0;
      cfg.relax_iterations = 20;
      cfg.relax_factor = 0.3;
      cfg.relax_translate = translate;
      cfg.relax_gradient_limit = 0.05;
    });
    // Each particle's density at its own h from h = h_fact s m / rho (h_fact 1, s the ramp scale),
    // iterated to a fixed point, as the density solve would.
    double worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      double h = p.h[i], rho = 0.0;
      for (int it = 0; it < 200; ++it) {
        rho = 0.0;
        for (std::size_t j = 0; j < p.size(); ++j)
          rho += p.mass[j] * kernels::Bound<kernels::Quintic, 1>::w(box.separation(p.pos[i], p.pos[j]).norm(), h);
        h = 0.5 * h + 0.5 * p.h_scale[i] * p.mass[i] / rho;
      }
      worst = std::max(worst, std::abs(rho - 1.0));
    }
    return worst;
  };
  // Measured: 1.46% without the translation, 0.84% with it.
  const double separation_only = peak(false), with_translation = peak(true);
  EXPECT_GT(separation_only, 0.012);
  EXPECT_LT(with_translation, 0.7 * separation_only);
}
