// The viscosity's continuum coefficient against the literature's closed forms and a direct lattice sum.
#include "reference/analytic/sph_viscosity.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "reference/analytic/kernels.hpp"

namespace aprsph::reference {
namespace {

TEST(SphViscosity, CubicMeanDistanceIs31Over35In3D) {
  // The M4 moment behind Lodato & Price (2010)'s 31/525: int q W 4 pi q^2 dq = 31/35.
  EXPECT_NEAR(kernel_mean_distance("cubic", 3), 31.0 / 35.0, 1e-13);
}

TEST(SphViscosity, CubicShearCoefficientIsTwice31Over525In3D) {
  EXPECT_NEAR(av_shear_coefficient("cubic", 3), 62.0 / 525.0, 1e-13);
}

// The same coefficient from the pair sum itself: on a fine 1D lattice (spacing dx << h) the
// viscous acceleration of a quadratic velocity field v = x^2/2 (v'' = 1) is
// alpha c sum_b dx (v_ab rhat) rhat W'(r_ab) = D_L v''; D_L / (alpha c h) = 3 nu / (alpha c h).
TEST(SphViscosity, MatchesADirectLatticeSumIn1D) {
  for (const std::string& name : kernel_names()) {
    const Kernel k = Kernel::from_name(name, 1);
    const double h = 1.0, dx = 1e-3;
    double sum = 0.0;
    const int n = static_cast<int>(k.support() * h / dx) + 1;
    for (int b = -n; b <= n; ++b) {
      if (b == 0) continue;
      const double r = -b * dx;            // x_a - x_b with x_a = 0
      const double v_ab = -0.5 * r * r;    // v(0) - v(x_b) for v = x^2/2
      const double rhat = r > 0 ? 1.0 : -1.0;
      sum += dx * v_ab * rhat * rhat * k.dw_dr(std::abs(r), h);
    }
    EXPECT_NEAR(sum, 3.0 * av_shear_coefficient(name, 1), 1e-5) << name;
  }
}

TEST(SphViscosity, DampingRateScalesAsAlphaCHK2) {
  const double g = av_sound_damping_rate("quintic", 3, 1.0, 1.0, 0.01, 6.0);
  EXPECT_NEAR(av_sound_damping_rate("quintic", 3, 0.5, 2.0, 0.04, 3.0), g, 1e-15);
  EXPECT_NEAR(g, 0.75 * av_shear_coefficient("quintic", 3) * 0.01 * 36.0, 1e-15);
}

// The lattice sum tends to the continuum rate when the lattice is fine under the kernel (h = 4 dx)
// and the wave long (k h = 0.1): what is left, 0.06-0.15%, is the (k h)^2 term of the kernel integral.
TEST(SphViscosity, LatticeRateTendsToTheContinuumRate) {
  const double pi = std::acos(-1.0), dx = 1.0 / 256;
  for (const char* name : {"cubic", "quintic", "wendland2"})
    for (int d = 1; d <= 2; ++d) {
      const double h = 4.0 * dx, k = 2.0 * pi;
      EXPECT_NEAR(av_sound_damping_rate_lattice(name, d, 1.0, 1.0, h, k, dx) / av_sound_damping_rate(name, d, 1.0, 1.0, h, k),
                  1.0, 2e-3)
          << name << " d=" << d;
    }
}

}  // namespace
}  // namespace aprsph::reference
