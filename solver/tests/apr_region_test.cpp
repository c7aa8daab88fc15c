// Tests of APR zones and configuration: nested depths, refine and derefine modes, several regions,
// moving and tracking centres, periodic edges, and validation messages.
#include <gtest/gtest.h>

#include "solver/apr/apr_update.hpp"
#include "solver/apr/apr_zones.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

template <int D>
AprRegion<D> region(const Vec<D>& c, double inner, double shell, int levels) {
  AprRegion<D> r;
  r.centre = c;
  r.inner_radius = inner;
  r.shell_width = shell;
  r.levels = levels;
  return r;
}

}  // namespace

TEST(AprRegion, NestedZoneDepths) {
  const auto r = region<1>(Vec<1>(0.0), 0.1, 0.2, 3);  // radii 0.5, 0.3, 0.1
  Box<1> box;
  auto depth = [&](double x) { return r.depth(Vec<1>(x), r.centre, box, 0.0); };
  EXPECT_EQ(depth(0.05), 3);
  EXPECT_EQ(depth(-0.2), 2);
  EXPECT_EQ(depth(0.4), 1);
  EXPECT_EQ(depth(0.6), 0);
  EXPECT_EQ(r.depth(Vec<1>(0.6), r.centre, box, 0.15), 1);  // the hysteresis margin grows zones
}

TEST(AprRegion, RefineAndDerefineModes) {
  Box<2> box;
  AprConfig<2> cfg;
  cfg.max_level = 4;
  cfg.regions.push_back(region<2>(Vec<2>(0.5, 0.5), 0.1, 0.1, 2));
  {
    const AprZones<2> z(cfg, box, {Vec<2>(0.5, 0.5)});
    EXPECT_EQ(z.target(Vec<2>(0.55, 0.5)), 2);
    EXPECT_EQ(z.target(Vec<2>(0.65, 0.5)), 1);
    EXPECT_EQ(z.target(Vec<2>(0.9, 0.5)), 0);
  }
  cfg.mode = AprMode::derefine;
  const AprZones<2> z(cfg, box, {Vec<2>(0.5, 0.5)});
  EXPECT_EQ(z.target(Vec<2>(0.55, 0.5)), 2);
  EXPECT_EQ(z.target(Vec<2>(0.65, 0.5)), 3);
  EXPECT_EQ(z.target(Vec<2>(0.9, 0.5)), 4);
}

TEST(AprRegion, DerefineModeMergesInside) {
  Box<2> box;
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 32, 1.0, 1.2, 1.0);
  AprConfig<2> cfg;
  cfg.mode = AprMode::derefine;
  cfg.max_level = 2;
  cfg.regions.push_back(region<2>(Vec<2>(0.5, 0.5), 0.15, 0.1, 2));
  const std::size_t n0 = p.size();
  const AprTotals a = apr_totals(p);
  const AprLedger l = apr_update(p, box, cfg, 0.0);
  EXPECT_GT(l.merges, 0);
  EXPECT_EQ(l.splits, 0);
  EXPECT_GT(l.n_level[0], 0);
  EXPECT_GT(l.n_level[1], 0);
  EXPECT_GT(l.n_level[2], static_cast<long>(n0) / 2);
  EXPECT_LT(p.size(), n0);
  EXPECT_NEAR(apr_totals(p).mass, a.mass, 1e-15);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.mass[i], std::ldexp(1.0 / 1024, 2 - p.level[i]));  // m(l) = m(0) / 2^l
}

TEST(AprRegion, SeveralRegionsTakeTheFinestLevel) {
  Box<2> box;
  AprConfig<2> cfg;
  cfg.regions.push_back(region<2>(Vec<2>(0.2, 0.2), 0.1, 0.1, 1));
  cfg.regions.push_back(region<2>(Vec<2>(0.7, 0.7), 0.1, 0.1, 3));
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 20, 1.0, 1.2, 1.0);
  apr_update(p, box, cfg, 0.0);
  int near_a = 0, near_b = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if ((p.pos[i] - Vec<2>(0.2, 0.2)).norm() < 0.08) {
      EXPECT_EQ(p.level[i], 1);
      ++near_a;
    }
    if ((p.pos[i] - Vec<2>(0.7, 0.7)).norm() < 0.08) {
      EXPECT_EQ(p.level[i], 3);
      ++near_b;
    }
  }
  EXPECT_GT(near_a, 0);
  EXPECT_GT(near_b, 0);
  const AprZones<2> z(cfg, box, {Vec<2>(0.2, 0.2), Vec<2>(0.25, 0.25)});
  EXPECT_EQ(z.target(Vec<2>(0.22, 0.22)), 3);  // overlapping: the deeper zone wins
}

TEST(AprRegion, TracksAMovingPoint) {
  Box<2> box;
  AprConfig<2> cfg;
  auto r = region<2>(Vec<2>::Zero(), 0.15, 0.1, 1);
  r.kind = RegionKind::track_point;
  r.point = [](double t) { return Vec<2>(0.25 + 0.5 * t, 0.5); };
  cfg.regions.push_back(r);
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 20, 1.0, 1.2, 1.0);
  const std::size_t n0 = p.size();
  auto level_near = [&](const Vec<2>& x) {
    int lmax = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((p.pos[i] - x).norm() < 0.1) lmax = std::max<int>(lmax, p.level[i]);
    return lmax;
  };
  apr_update(p, box, cfg, 0.0);
  EXPECT_EQ(level_near(Vec<2>(0.25, 0.5)), 1);
  EXPECT_EQ(level_near(Vec<2>(0.75, 0.5)), 0);
  for (int s = 1; s <= 10; ++s) apr_update(p, box, cfg, 0.1 * s);  // the point moves to x = 0.75
  EXPECT_EQ(level_near(Vec<2>(0.25, 0.5)), 0);
  EXPECT_EQ(level_near(Vec<2>(0.75, 0.5)), 1);
  EXPECT_GT(p.size(), n0);
}

TEST(AprRegion, StraddlesAPeriodicEdge) {
  Box<2> box;
  box.periodic = {true, true};
  AprConfig<2> cfg;
  cfg.regions.push_back(region<2>(Vec<2>(0.02, 0.5), 0.12, 0.1, 1));
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 20, 1.0, 1.2, 1.0);
  std::vector<int> expect(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    expect[i] = box.separation(p.pos[i], Vec<2>(0.02, 0.5)).norm() < 0.12 ? 1 : 0;
  std::map<ParticleId, int> want;
  for (std::size_t i = 0; i < p.size(); ++i) want[p.id[i]] = expect[i];
  apr_update(p, box, cfg, 0.0);
  int wrapped = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int w = p.level[i] == 0 ? want[p.id[i]] : want[p.parent_id[i]];
    EXPECT_EQ(p.level[i], w);
    for (int k = 0; k < 2; ++k) EXPECT_TRUE(p.pos[i][k] >= 0.0 && p.pos[i][k] < 1.0);
    if (p.level[i] == 1 && p.pos[i][0] > 0.5) ++wrapped;
  }
  EXPECT_GT(wrapped, 0);  // refined particles on the far side of the edge
}

TEST(AprRegion, MovingCentreWrapsAndTrackedParticleIsFollowed) {
  Box<2> box;
  box.periodic = {true, true};
  auto m = region<2>(Vec<2>(0.9, 0.5), 0.1, 0.1, 1);
  m.kind = RegionKind::moving;
  m.velocity = Vec<2>(0.2, 0.0);
  ParticleSet<2> p;
  test_util::fill_lattice(p, box, 10, 1.0, 1.2, 1.0);
  EXPECT_NEAR(m.update_centre(p, box, 1.0)[0], 0.1, 1e-15);
  // A tracked particle is split: the region follows a child via parent_id.
  AprConfig<2> cfg;
  auto t = region<2>(Vec<2>::Zero(), 0.1, 0.1, 1);
  t.kind = RegionKind::track_particle;
  t.particle_id = p.id[44];
  const Vec<2> x44 = p.pos[44];
  cfg.regions.push_back(t);
  apr_update(p, box, cfg, 0.0);
  const Vec<2> c = cfg.regions[0].update_centre(p, box, 0.0);
  EXPECT_NE(cfg.regions[0].particle_id, t.particle_id);
  EXPECT_LT((c - x44).norm(), 0.05);
}

TEST(AprRegion, CentreOfMassAcrossPeriodicEdge) {
  Box<1> box;
  box.periodic = {true};
  ParticleSet<1> p;
  p.append(Vec<1>(0.95), Vec<1>::Zero(), 1.0, 0.01, 1.0);
  p.append(Vec<1>(0.05), Vec<1>::Zero(), 1.0, 0.01, 1.0);
  AprRegion<1> r;
  r.kind = RegionKind::centre_of_mass;
  const double c = r.update_centre(p, box, 0.0)[0];
  EXPECT_LT(std::min(c, 1.0 - c), 1e-12);  // the clump's centre is at the edge, not at 0.5
}

// Zones about point masses: one follows the star with the given ID as it moves, one the point
// masses' centre of mass (a binary's); a vanished ID leaves the zone where it was last seen.
TEST(AprRegion, FollowsAPointMassAndTheirCentreOfMass) {
  Box<2> box;
  ParticleSet<2> p;
  PointMassSet<2> pm;
  PointMassSpec<2> s;
  s.mass = 0.75;
  s.pos = Vec<2>(-0.25, 0.0);
  pm.add(s, 7);
  s.mass = 0.25;
  s.pos = Vec<2>(0.75, 0.0);
  pm.add(s, 8);
  auto star = region<2>(Vec<2>::Zero(), 0.1, 0.1, 1);
  star.kind = RegionKind::track_point_mass;
  star.particle_id = 8;
  auto com = region<2>(Vec<2>(3.0, 3.0), 0.5, 0.1, 1);
  com.kind = RegionKind::point_mass_com;
  EXPECT_EQ(star.update_centre(p, box, 0.0, &pm), Vec<2>(0.75, 0.0));
  EXPECT_LT(com.update_centre(p, box, 0.0, &pm).norm(), 1e-16);
  pm.pos[1] = Vec<2>(0.0, 0.75);  // the planet moves on
  pm.pos[0] = Vec<2>(0.0, -0.25);
  EXPECT_EQ(star.update_centre(p, box, 1.0, &pm), Vec<2>(0.0, 0.75));
  EXPECT_LT(com.update_centre(p, box, 1.0, &pm).norm(), 1e-16);
  pm.id[1] = 9;  // accreted or removed: the zone stays where it was
  EXPECT_EQ(star.update_centre(p, box, 2.0, &pm), Vec<2>(0.0, 0.75));
}

TEST(AprConfig, ValidationNamesTheBadField) {
  auto expect_field = [&](AprConfig<3> cfg, const std::string& field) {
    try {
      cfg.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  AprConfig<3> good;
  good.regions.push_back(region<3>(Vec<3>::Constant(0.5), 0.1, 0.1, 2));
  EXPECT_NO_THROW(good.validate());
  auto c = good;
  c.max_level = 0;
  expect_field(c, "max_level");
  c = good;
  c.buffer = -1;
  expect_field(c, "buffer");
  c = good;
  c.regions[0].levels = 0;
  expect_field(c, "regions[0].levels");
  c = good;
  c.regions[0].inner_radius = 0.0;
  expect_field(c, "regions[0].inner_radius");
  c = good;
  c.regions[0].shell_width = 0.0;
  expect_field(c, "regions[0].shell_width");
  c = good;
  c.regions[0].inner_radius = INFINITY;
  expect_field(c, "regions[0].inner_radius");
  c = good;
  c.regions[0].levels = 1;
  c.regions[0].shell_width = INFINITY;  // unused with one level, but 0 * inf = NaN in depth()
  expect_field(c, "regions[0].shell_width");
  c = good;
  c.buffer = INFINITY;
  expect_field(c, "buffer");
  // Wider than half the periodic box: valid, the zone is the union of the sphere and its images
  // (AprRegion.WideZoneInAThinPeriodicTubeIsASlab).
  c = good;
  c.regions[0].inner_radius = 0.45;
  EXPECT_NO_THROW(c.validate());
  c = good;
  c.regions[0].kind = RegionKind::track_point;
  expect_field(c, "regions[0].point");
  c = good;
  c.split_nn_factor = 0.7;
  expect_field(c, "split_nn_factor");
  c = good;
  c.max_level = 12;
  c.regions[0].levels = 12;
  c.regions[0].shell_width = 0.01;
  EXPECT_NO_THROW(c.validate());
}
