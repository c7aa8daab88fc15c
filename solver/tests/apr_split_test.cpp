// Tests of APR splitting: conservation, the separation rule, children's h, IDs and direction,
// many levels at once, and bit-for-bit determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <map>
#include <random>

#include "solver/apr/apr_split.hpp"
#include "solver/apr/apr_update.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// An n^D jittered lattice in the unit box with random masses, velocities and thermal energies.
template <int D>
ParticleSet<D> random_scene(int n, unsigned seed, const Box<D>& box) {
  ParticleSet<D> p;
  test_util::fill_lattice(p, box, n, 1.0, 1.2, 1.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) {
      p.pos[i][k] += 0.2 * u(rng) / n;
      p.vel[i][k] = u(rng);
      p.acc[i][k] = u(rng);
    }
    p.mass[i] *= 1.0 + 0.5 * u(rng);
    p.u[i] = 1.5 + u(rng);
    p.dudt[i] = u(rng);
    p.alpha[i] = 0.5 + 0.5 * u(rng);
  }
  return p;
}

// A refine region covering the whole unit box with `levels` levels.
template <int D>
AprConfig<D> cover_all(int levels) {
  AprConfig<D> cfg;
  AprRegion<D> r;
  r.centre = Vec<D>::Constant(0.5);
  r.inner_radius = 10.0;
  r.shell_width = 1.0;
  r.levels = levels;
  cfg.regions.push_back(r);
  return cfg;
}

template <int D>
void expect_split_conserves(unsigned seed) {
  Box<D> box;
  auto p = random_scene<D>(D == 1 ? 64 : D == 2 ? 16 : 8, seed, box);
  const std::size_t n0 = p.size();
  std::map<ParticleId, double> parent_mass;
  for (std::size_t i = 0; i < n0; ++i) parent_mass[p.id[i]] = p.mass[i];
  auto cfg = cover_all<D>(1);
  const AprTotals a = apr_totals(p);
  const AprLedger l = apr_update(p, box, cfg, 0.0);
  const AprTotals b = apr_totals(p);
  ASSERT_EQ(p.size(), 2 * n0);
  EXPECT_EQ(l.splits, static_cast<long>(n0));
  EXPECT_EQ(l.merges, 0);
  // Mass exactly: halving a double is exact, so each parent's children sum to it bit for bit.
  std::map<ParticleId, double> child_sum;
  for (std::size_t i = 0; i < p.size(); ++i) child_sum[p.parent_id[i]] += p.mass[i];
  for (const auto& [id, m] : parent_mass) EXPECT_EQ(child_sum[id], m) << "parent " << id;
  // Totals: children share the parent's velocity, so momentum, kinetic and thermal energy change
  // only by the final rounding of the compensated sums (a few eps). Angular momentum also sees the
  // rounding of x +- d/2 t, eps |x| per child.
  EXPECT_LE(std::abs(b.mass - a.mass), 2 * kEps * a.mass);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(b.momentum[k] - a.momentum[k]), 1e-14 * a.momentum_scale);
    EXPECT_LE(std::abs(b.angular_momentum[k] - a.angular_momentum[k]), 1e-13 * a.angular_scale);
  }
  EXPECT_LE(std::abs(b.kinetic - a.kinetic), 1e-14 * a.kinetic);
  EXPECT_LE(std::abs(b.thermal - a.thermal), 1e-14 * a.thermal);
  EXPECT_EQ(l.d_mass, b.mass - a.mass);
  EXPECT_EQ(l.n_level[1], static_cast<long>(2 * n0));
}

}  // namespace

TEST(AprSplit, ConservesEverything3D) { expect_split_conserves<3>(11); }
TEST(AprSplit, ConservesEverything2D) { expect_split_conserves<2>(12); }
TEST(AprSplit, ConservesEverything1D) { expect_split_conserves<1>(13); }

TEST(AprSplit, SeparationIsMinOfFractionOfHAndNearestNeighbour) {
  // Two particles at distance s: with h large the 0.35 s rule wins, with h small the 0.2 h rule.
  for (const double h : {1.0, 0.1}) {
    ParticleSet<3> p;
    const double s = 0.2;
    p.append(Vec<3>(0.4, 0.5, 0.5), Vec<3>::Zero(), 1.0, h, 1.0);
    p.append(Vec<3>(0.4 + s, 0.5, 0.5), Vec<3>::Zero(), 1.0, h, 1.0);
    Box<3> box;
    auto cfg = cover_all<3>(1);
    apr_update(p, box, cfg, 0.0);
    ASSERT_EQ(p.size(), 4u);
    const double expect = std::min(0.2 * h, 0.35 * s);
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t j = i + 1; j < 4; ++j)
        if (p.parent_id[i] == p.parent_id[j]) {
          EXPECT_NEAR((p.pos[i] - p.pos[j]).norm(), expect, 8 * kEps);
        }
  }
}

TEST(AprSplit, ChildrenHaveScaledHFreshIdsAndParentId) {
  Box<2> box;
  auto p = random_scene<2>(8, 5, box);
  std::map<ParticleId, double> parent_h;
  std::map<ParticleId, Vec<2>> parent_x;
  for (std::size_t i = 0; i < p.size(); ++i) parent_h[p.id[i]] = p.h[i], parent_x[p.id[i]] = p.pos[i];
  const ParticleId first_fresh = p.ids.next;
  auto cfg = cover_all<2>(1);
  apr_update(p, box, cfg, 0.0);
  std::map<ParticleId, int> seen, per_parent;
  std::map<ParticleId, Vec<2>> centroid;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.id[i], first_fresh);
    EXPECT_EQ(++seen[p.id[i]], 1) << "duplicate id";
    ASSERT_TRUE(parent_h.count(p.parent_id[i]));
    EXPECT_EQ(p.h[i], parent_h[p.parent_id[i]] * std::pow(2.0, -0.5));  // h 2^(-1/D), D = 2
    ++per_parent[p.parent_id[i]];
    auto it = centroid.try_emplace(p.parent_id[i], Vec<2>::Zero()).first;  // Eigen does not zero-initialise
    it->second += 0.5 * p.pos[i];
  }
  // Two children per parent, placed symmetrically about it.
  for (const auto& [id, n] : per_parent) {
    EXPECT_EQ(n, 2);
    EXPECT_LE((centroid[id] - parent_x[id]).norm(), 4 * kEps);
  }
}

// AprConfig::child_alpha: children start with at least that viscosity alpha; negative keeps
// the parent's (random_scene gives alpha in [0.5, 1)).
TEST(AprSplit, ChildrenStartWithTheChildAlpha) {
  for (const double child_alpha : {-1.0, 0.7}) {
    Box<2> box;
    auto p = random_scene<2>(9, 5, box);
    std::map<ParticleId, double> parent_alpha;
    for (std::size_t i = 0; i < p.size(); ++i) parent_alpha[p.id[i]] = p.alpha[i];
    auto cfg = cover_all<2>(1);
    cfg.child_alpha = child_alpha;
    apr_update(p, box, cfg, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i)
      EXPECT_EQ(p.alpha[i], std::max(parent_alpha[p.parent_id[i]], child_alpha)) << child_alpha;
  }
}

TEST(AprSplit, ChildrenLieAlongTheBoundary) {
  // The children's offset is perpendicular to n = (x - c)/|x - c| in 2D and 3D.
  Box<3> box;
  auto p = random_scene<3>(6, 7, box);
  AprConfig<3> cfg;
  AprRegion<3> r;
  r.centre = Vec<3>(0.5, 0.5, 0.5);
  r.inner_radius = 0.3;
  cfg.regions.push_back(r);
  std::map<ParticleId, Vec<3>> parent_x;
  for (std::size_t i = 0; i < p.size(); ++i) parent_x[p.id[i]] = p.pos[i];
  apr_update(p, box, cfg, 0.0);
  int checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.level[i] == 0) continue;
    const Vec<3> x0 = parent_x[p.parent_id[i]];
    const Vec<3> n = (x0 - r.centre).normalized();
    const Vec<3> t = (p.pos[i] - x0).normalized();
    EXPECT_LE(std::abs(t.dot(n)), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 10);
  // The 3D direction within the plane follows the particle ID: not all the same.
  const Vec<3> n(0.0, 0.0, 1.0);
  EXPECT_GT((split_direction<3>(n, 1) - split_direction<3>(n, 2)).norm(), 0.1);
  EXPECT_LE(std::abs(split_direction<3>(n, 12345).dot(n)), 1e-15);
  EXPECT_LE(std::abs(split_direction<2>(Vec<2>(0.6, 0.8), 3).dot(Vec<2>(0.6, 0.8))), 1e-15);
}

// The curvature correction: its formula, and a whole zone split at once with it. Children then
// sit at their parent's distance from the zone centre to O(a^4/r^3), where plain tangential
// children sit a^2/(2r) farther out; the new children's centre of mass and angular momentum stay
// as they were (random velocities, so the spin constraint is not trivial).
template <int D>
void expect_curvature_keeps_radii(unsigned seed) {
  const Vec<D> n = Vec<D>::Unit(0);
  EXPECT_NEAR(split_curvature_shift<D>(n, 0.2, 0.01, 0).dot(n), -0.5 * 1e-4 / 0.2, 1e-15);
  EXPECT_NEAR(split_curvature_shift<D>(n, 0.2, 0.01, D - 1).dot(n), 0.5 * (D - 1) * 1e-4 / 0.2, 1e-15);
  if constexpr (D == 3) {
    EXPECT_NEAR(split_curvature_shift<D>(n, 0.2, 0.01, 1).dot(n), -0.5 * 1e-4 / 0.2, 1e-15);
  }
  EXPECT_EQ(split_curvature_shift<D>(n, 0.0, 0.01, 0).norm(), 0.0);
  EXPECT_NEAR(split_curvature_shift<D>(n, 0.01, 0.05, 0).dot(n), -0.25 * 0.01, 1e-15);  // the cap
  for (const bool on : {false, true}) {
    Box<D> box;
    auto p = random_scene<D>(D == 2 ? 16 : 8, seed, box);
    AprConfig<D> cfg;
    AprRegion<D> r;
    r.centre = Vec<D>::Constant(0.5);
    r.inner_radius = 0.35;
    cfg.regions.push_back(r);
    cfg.split_curvature = on;
    std::map<ParticleId, Vec<D>> parent_x;
    for (std::size_t i = 0; i < p.size(); ++i) parent_x[p.id[i]] = p.pos[i];
    auto mass_moment = [&p] {  // no particle leaves [0.1, 0.9]^D, so nothing wraps
      Vec<D> s = Vec<D>::Zero();
      for (std::size_t i = 0; i < p.size(); ++i) s += p.mass[i] * p.pos[i];
      return s;
    };
    const Vec<D> moment_a = mass_moment();
    const AprTotals a = apr_totals(p);
    const AprLedger l = apr_update(p, box, cfg, 0.0);
    EXPECT_LE((mass_moment() - moment_a).norm(), 1e-15);
    const AprTotals b = apr_totals(p);
    ASSERT_GT(l.splits, 10);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(b.momentum[k] - a.momentum[k]), 1e-14 * a.momentum_scale);
      EXPECT_LE(std::abs(b.angular_momentum[k] - a.angular_momentum[k]), 1e-13 * a.angular_scale);
    }
    // (r_child - r_parent) / (a^2 / (2 r_parent)), averaged: 1 for plain tangential children, 0
    // with the shift (single children also take the spin restoration's small rotation).
    double sum = 0.0;
    long count = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.level[i] == 0) continue;
      const Vec<D> x0 = parent_x[p.parent_id[i]];
      const double r0 = (x0 - r.centre).norm();
      const double a2 = (p.pos[i] - x0).squaredNorm();
      if (r0 < 4.0 * std::sqrt(a2)) continue;  // near the centre the shift is capped
      sum += ((p.pos[i] - r.centre).norm() - r0) / (0.5 * a2 / r0);
      ++count;
    }
    ASSERT_GT(count, 10);
    if (on) {
      EXPECT_LT(std::abs(sum / count), 0.05);
    } else {
      EXPECT_GT(sum / count, 0.95);
    }
  }
}

TEST(AprSplit, CurvatureShiftKeepsEachChildAtItsParentsRadius2D) { expect_curvature_keeps_radii<2>(21); }
TEST(AprSplit, CurvatureShiftKeepsEachChildAtItsParentsRadius3D) { expect_curvature_keeps_radii<3>(22); }

// Several levels in one update: the k-th split of a particle turns to the directions not yet
// used (2D: tangent, then normal), each halving the spacing along its own direction, so the four
// grandchildren of a lattice particle form the half-spacing square and not a line.
TEST(AprSplit, SeveralLevelsAtOnceFillTheDirectionsInTurn) {
  Box<2> box;
  ParticleSet<2> p;
  p.append(Vec<2>(0.7, 0.5), Vec<2>::Zero(), 1.0, 0.1, 1.0);
  p.append(Vec<2>(0.6, 0.5), Vec<2>::Zero(), 1.0, 0.1, 1.0);  // nearest neighbour 0.1 away
  p.enable_apr();
  AprConfig<2> cfg;
  AprRegion<2> r;
  r.centre = Vec<2>(0.5, 0.5);
  r.inner_radius = 0.15;  // only the particle at 0.6 is inside; its normal is +x
  r.shell_width = 0.1;
  r.levels = 2;
  cfg.regions.push_back(r);
  cfg.max_level = 2;
  cfg.split_h_factor = 1.0;
  cfg.split_nn_factor = 0.5;
  const AprZones<2> zones(cfg, box, std::vector<Vec<2>>{r.centre});
  split_particles<2>(p, box, zones, cfg, nullptr, nullptr);
  std::vector<Vec<2>> grand;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.level[i] == 2) grand.push_back(p.pos[i] - Vec<2>(0.6, 0.5));
  ASSERT_EQ(grand.size(), 4u);
  // Near the corners (+-0.025, +-0.025): d = 0.5 r_nn along y, then 0.5 r_nn along each child's
  // own normal (tilted by atan(0.25) at y = 0.5 +- 0.025, so cousins come 0.038 apart). Along one
  // line, as before, the closest two were 0.25 r_nn = 0.025 apart and all had x = 0.6.
  double closest = INFINITY;
  for (std::size_t a = 0; a < grand.size(); ++a) {
    EXPECT_GT(std::abs(grand[a][0]), 0.02);
    EXPECT_LT(std::abs(grand[a][1]), 0.035);
    for (std::size_t b = a + 1; b < grand.size(); ++b) closest = std::min(closest, (grand[a] - grand[b]).norm());
  }
  EXPECT_GT(closest, 0.035);
}

TEST(AprSplit, TenLevelsInOneUpdate) {
  Box<3> box;
  ParticleSet<3> p;
  for (int k = 0; k < 4; ++k) p.append(Vec<3>(0.3 + 0.1 * k, 0.5, 0.5), Vec<3>(k, 1, 0), 0.75, 0.05, 1.0 + k);
  auto cfg = cover_all<3>(10);
  const AprTotals a = apr_totals(p);
  apr_update(p, box, cfg, 0.0);
  ASSERT_EQ(p.size(), 4u * 1024u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.level[i], 10);
    EXPECT_EQ(p.mass[i], 0.75 / 1024.0);  // m(l) = m(0) / 2^l, exact in binary
  }
  const AprTotals b = apr_totals(p);
  EXPECT_EQ(b.mass, a.mass);
  EXPECT_LE(std::abs(b.kinetic - a.kinetic), 4 * kEps * a.kinetic);
  EXPECT_LE(std::abs(b.thermal - a.thermal), 4 * kEps * a.thermal);
}

TEST(AprSplit, SameInputSameBits) {
  auto run = [] {
    Box<3> box;
    box.periodic = {true, true, true};
    auto p = random_scene<3>(8, 21, box);
    AprConfig<3> cfg;
    AprRegion<3> r;
    r.centre = Vec<3>(0.1, 0.5, 0.5);
    r.inner_radius = 0.15;
    r.shell_width = 0.1;
    r.levels = 3;
    cfg.regions.push_back(r);
    for (int s = 0; s < 5; ++s) {
      cfg.regions[0].centre[0] += 0.05;
      apr_update(p, box, cfg, 0.0);
    }
    return p;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.pos.data(), b.pos.data(), a.size() * sizeof(Vec<3>)), 0);
  EXPECT_EQ(std::memcmp(a.vel.data(), b.vel.data(), a.size() * sizeof(Vec<3>)), 0);
  EXPECT_EQ(std::memcmp(a.u.data(), b.u.data(), a.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.h.data(), b.h.data(), a.size() * sizeof(double)), 0);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.level, b.level);
}

namespace {

// A tube open in x ([-0.5, 0.5]) and periodic in y and z, 0.08 wide (Phantom's 3D Sod tube at
// nx = 128 is 0.081 x 0.077), with a zone of radius 0.15 about (0.1, 0.04, 0.04): R is almost four
// half-widths, so the sphere and its periodic images make a slab with curved caps.
constexpr double kTubeWidth = 0.08, kSlabRadius = 0.15;
const Vec<3> kSlabCentre(0.1, 0.04, 0.04);

Box<3> thin_tube() {
  Box<3> box;
  box.lo = Vec<3>(-0.5, 0.0, 0.0);
  box.hi = Vec<3>(0.5, kTubeWidth, kTubeWidth);
  box.periodic = {false, true, true};
  return box;
}

AprConfig<3> slab_zone() {
  AprConfig<3> cfg;
  AprRegion<3> r;
  r.centre = kSlabCentre;
  r.inner_radius = kSlabRadius;
  r.levels = 1;
  cfg.regions.push_back(r);
  cfg.max_level = 1;
  cfg.buffer = 0.02;
  return cfg;
}

// The images of the centre by brute force: the one nearest x (two images each way is plenty).
Vec<3> nearest_image(const Vec<3>& x, const Vec<3>& c) {
  Vec<3> best = c;
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b) {
      const Vec<3> img = c + Vec<3>(0.0, a * kTubeWidth, b * kTubeWidth);
      if ((x - img).norm() < (x - best).norm()) best = img;
    }
  return best;
}

// 100 x 8 x 8 particles at spacing 0.01, jittered and shifted so that a row sits 1e-4 above the
// periodic edges in y and z (children of those parents wrap), with random v, u and masses.
ParticleSet<3> tube_particles(unsigned seed, const Box<3>& box) {
  ParticleSet<3> p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dx = 0.01;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) {
        Vec<3> x(-0.495 + i * dx, 1e-4 + j * dx, 1e-4 + k * dx);
        if (j > 0 && k > 0)
          for (int a = 0; a < 3; ++a) x[a] += 0.2 * dx * u(rng);
        box.wrap(x);
        p.append(x, Vec<3>(u(rng), u(rng), u(rng)), 1e-6 * (1.0 + 0.5 * u(rng)), 1.2 * dx, 1.5 + u(rng));
      }
  return p;
}

}  // namespace

// A zone wider than half the periodic lengths is the union of the sphere and its images: inside
// exactly where some image is within R, the whole cross-section inside where even its farthest
// point (half-diagonal 0.057 from the axis) is, nothing beyond R along x; normals are radial from
// the nearest image.
TEST(AprSplit, WideZoneInAThinPeriodicTubeIsASlab) {
  const Box<3> box = thin_tube();
  const AprConfig<3> cfg = slab_zone();
  EXPECT_NO_THROW(cfg.validate());
  const AprZones<3> zones(cfg, box, {kSlabCentre});
  const double half_diagonal = std::sqrt(0.5) * kTubeWidth;
  const double full = std::sqrt(kSlabRadius * kSlabRadius - half_diagonal * half_diagonal);  // 0.139
  std::mt19937_64 rng(31);
  long in_cap = 0, out_cap = 0, normals = 0;
  for (int s = 0; s < 20000; ++s) {
    const Vec<3> x = test_util::random_point(rng, box);
    const Vec<3> img = nearest_image(x, kSlabCentre);
    const bool inside = (x - img).norm() < kSlabRadius;
    Vec<3> n;
    ASSERT_EQ(zones.target(x, 0.0, &n), inside ? 1 : 0) << x.transpose();
    const double ax = std::abs(x[0] - kSlabCentre[0]);
    if (ax < full) {
      EXPECT_TRUE(inside) << x.transpose();
    }
    if (ax >= kSlabRadius) {
      EXPECT_FALSE(inside) << x.transpose();
    }
    if (ax >= full && ax < kSlabRadius) ++(inside ? in_cap : out_cap);
    if (ax > 0.5 * kSlabRadius) {  // away from the centre plane the nearest image is unique
      EXPECT_LE((n - (x - img).normalized()).norm(), 1e-12) << x.transpose();
      ++normals;
    }
  }
  EXPECT_GT(in_cap, 50);  // the caps are curved: partly inside, partly outside
  EXPECT_GT(out_cap, 50);
  EXPECT_GT(normals, 5000);
  // The merge hysteresis grows the union by the buffer: on the axis the cap moves from R to R + b.
  EXPECT_EQ(zones.target(Vec<3>(0.1 + kSlabRadius + 0.5 * cfg.buffer, 0.04, 0.04), cfg.buffer), 1);
  EXPECT_EQ(zones.target(Vec<3>(0.1 + kSlabRadius + 1.5 * cfg.buffer, 0.04, 0.04), cfg.buffer), 0);
}

// Splits in the slab conserve mass exactly and momentum and energy to round-off, with every child
// pair centred on its parent across the periodic edges and lying along the boundary (normal to
// the nearest image's radius); moving the zone away merges them back, again conserving.
TEST(AprSplit, SplitsAndMergesInAPeriodicSlabConserve) {
  const Box<3> box = thin_tube();
  AprConfig<3> cfg = slab_zone();
  auto p = tube_particles(41, box);
  const std::size_t n0 = p.size();
  std::map<ParticleId, Vec<3>> parent_x;
  std::map<ParticleId, double> parent_m;
  long in_zone = 0;
  for (std::size_t i = 0; i < n0; ++i) {
    parent_x[p.id[i]] = p.pos[i];
    parent_m[p.id[i]] = p.mass[i];
    in_zone += (p.pos[i] - nearest_image(p.pos[i], kSlabCentre)).norm() < kSlabRadius;
  }
  ASSERT_GT(in_zone, 1500);  // about 30 of the 100 slices, 64 particles each
  const AprTotals a = apr_totals(p);
  const AprLedger l = apr_update(p, box, cfg, 0.0);
  const AprTotals b = apr_totals(p);
  EXPECT_EQ(l.splits, in_zone);
  EXPECT_EQ(l.merges, 0);
  ASSERT_EQ(p.size(), n0 + in_zone);
  std::map<ParticleId, double> child_m;
  std::map<ParticleId, Vec<3>> offset_sum;
  long wrapped = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 1; k < 3; ++k) {
      EXPECT_GE(p.pos[i][k], box.lo[k]);
      EXPECT_LT(p.pos[i][k], box.hi[k]);
    }
    if (p.level[i] == 0) continue;
    const Vec<3> x0 = parent_x.at(p.parent_id[i]);
    child_m[p.parent_id[i]] += p.mass[i];
    const Vec<3> off = box.separation(p.pos[i], x0);
    wrapped += (p.pos[i] - x0).norm() > 0.5 * kTubeWidth;
    auto it = offset_sum.try_emplace(p.parent_id[i], Vec<3>::Zero()).first;
    it->second += off;
    const Vec<3> n = (x0 - nearest_image(x0, kSlabCentre)).normalized();
    EXPECT_LE(std::abs(off.normalized().dot(n)), 1e-9);
  }
  EXPECT_GT(wrapped, 0);  // some children crossed a periodic edge
  ASSERT_EQ(child_m.size(), static_cast<std::size_t>(in_zone));
  for (const auto& [id, m] : child_m) EXPECT_EQ(m, parent_m.at(id)) << "parent " << id;
  for (const auto& [id, s] : offset_sum) EXPECT_LE(s.norm(), 4 * kEps) << "parent " << id;  // rounding of x +- d/2 t
  EXPECT_LE(std::abs(b.mass - a.mass), 2 * kEps * a.mass);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(b.momentum[k] - a.momentum[k]), 1e-14 * a.momentum_scale);
  EXPECT_LE(std::abs(b.kinetic - a.kinetic), 1e-14 * a.kinetic);
  EXPECT_LE(std::abs(b.thermal - a.thermal), 1e-14 * a.thermal);

  // The zone moves to x = -0.35 (its slab spans [-0.5, -0.2]): the old slab's children merge
  // (energy-conserving merges: kinetic + thermal stays), the new slab splits. Measured: 1787 of
  // the 1879 pairs merge in three updates, and further updates add almost none. The merge tree
  // bisects positions unwrapped about the zone centre, but the slab spans the whole periodic
  // cross-section, so its candidates still straddle the cut (the antipode in y and z) and pairs
  // across it are not found (the same particles with y and z open: 1872).
  cfg.regions[0].centre[0] = -0.35;
  long merges = 0;
  for (int s = 0; s < 3; ++s) merges += apr_update(p, box, cfg, 0.0).merges;
  const AprTotals c = apr_totals(p);
  EXPECT_GT(merges, in_zone * 9 / 10);
  EXPECT_LE(std::abs(c.mass - a.mass), 4 * kEps * a.mass);
  for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(c.momentum[k] - a.momentum[k]), 1e-14 * a.momentum_scale);
  EXPECT_LE(std::abs(c.kinetic + c.thermal - a.kinetic - a.thermal), 1e-13 * (a.kinetic + a.thermal));
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 1; k < 3; ++k) {
      EXPECT_GE(p.pos[i][k], box.lo[k]);
      EXPECT_LT(p.pos[i][k], box.hi[k]);
    }
}
