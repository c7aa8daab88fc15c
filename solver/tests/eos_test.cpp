// The locally isothermal equation of state: the c_s(R) power law about the origin and about the
// point masses' centre of mass (cylindrical R in 3D), and the several-star form (Farris et al.
// 2014), which is the single-star law for one star and tends to it as the companion's mass -> 0.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/physics/eos.hpp"

using namespace aprsph;

namespace {

Eos local_eos(LocalIsothermalCentre c) {
  Eos e;
  e.kind = Eos::Kind::locally_isothermal;
  e.cs_iso = 0.05;
  e.r0 = 2.0;
  e.q_index = 0.25;
  e.centre = c;
  return e;
}

PointMassSet<3> binary(double q, double a) {
  PointMassSet<3> pm;
  const double m1 = 1.0 / (1.0 + q), m2 = q * m1;
  PointMassSpec<3> s;
  s.mass = m1;
  s.pos = Vec<3>(-q / (1.0 + q) * a, 0.0, 0.0);
  pm.add(s, 1);
  s.mass = m2;
  s.pos = Vec<3>(a / (1.0 + q), 0.0, 0.0);
  pm.add(s, 2);
  return pm;
}

}  // namespace

TEST(LocallyIsothermalEos, PowerLawAboutTheOriginAndTheCentreOfMass) {
  const Eos origin = local_eos(LocalIsothermalCentre::origin), com = local_eos(LocalIsothermalCentre::point_mass_com);
  PointMassSet<3> pm;
  PointMassSpec<3> s;
  s.pos = Vec<3>(0.3, -0.2, 0.1);
  pm.add(s, 1);
  for (double R : {0.5, 1.0, 2.0, 7.0}) {
    const double want = 0.05 * std::pow(R / 2.0, -0.25);
    for (double z : {0.0, 0.4}) {  // cylindrical: constant on vertical lines
      EXPECT_NEAR(origin.local_sound_speed<3>(Vec<3>(0.6 * R, 0.8 * R, z), pm), want, 1e-15);
      EXPECT_NEAR(com.local_sound_speed<3>(Vec<3>(0.3 + 0.8 * R, -0.2 - 0.6 * R, z), pm), want, 1e-15);
    }
    EXPECT_NEAR(origin.local_sound_speed<2>(Vec<2>(R, 0.0), PointMassSet<2>{}), want, 1e-15);
  }
  EXPECT_DOUBLE_EQ(origin.local_sound_speed<3>(Vec<3>(2.0, 0.0, 0.0), pm), 0.05);  // c_s0 at r0
}

TEST(LocallyIsothermalEos, TheBinaryFormTendsToTheSingleStarAsTheMassRatioVanishes) {
  const Eos many = local_eos(LocalIsothermalCentre::point_masses), one = local_eos(LocalIsothermalCentre::point_mass_com);
  // One star: the same law exactly (to rounding).
  PointMassSet<3> single;
  PointMassSpec<3> s;
  s.pos = Vec<3>(0.1, 0.2, 0.0);
  single.add(s, 1);
  const Vec<3> x(1.7, -0.4, 0.3);
  EXPECT_NEAR(many.local_sound_speed<3>(x, single) / one.local_sound_speed<3>(x, single), 1.0, 4e-16);
  // A binary a = 1 at R = 2.5: the relative difference from the single-star law about the centre
  // of mass falls linearly with q (the companion's share of the potential), a factor 10 per decade.
  double prev = 0.0;
  for (double q : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const auto pm = binary(q, 1.0);
    const double d = std::abs(many.local_sound_speed<3>(Vec<3>(0.0, 2.5, 0.0), pm) /
                                  one.local_sound_speed<3>(Vec<3>(0.0, 2.5, 0.0), pm) - 1.0);
    if (prev > 0.0) {
      EXPECT_NEAR(prev / d, 10.0, 0.3) << "q " << q << " difference " << d;
    }
    prev = d;
  }
  EXPECT_LT(prev, 1e-6);
}
