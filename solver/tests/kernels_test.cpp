// Kernel normalisation by quadrature in 1D/2D/3D and derivatives against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "solver/kernels/kernels.hpp"

using namespace aprsph::kernels;

namespace {

// Integral of W over all space for h = 1, by composite Simpson in r with the d-sphere surface.
template <class B, int D>
double integral() {
  const int n = 20000;  // Simpson on piecewise polynomials: error ~ (R/n)^4 f'''' -> far below 1e-10
  const double R = B::kSupport;
  double s = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double r = R * k / n;
    const double surface = D == 1 ? 2.0 : D == 2 ? 2.0 * kPi * r : 4.0 * kPi * r * r;
    const double wgt = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    s += wgt * surface * B::w(r, 1.0);
  }
  return s * R / n / 3.0;
}

template <class K>
void check_all_dims() {
  EXPECT_NEAR((integral<Bound<K, 1>, 1>()), 1.0, 1e-10) << K::kName << " 1D";
  EXPECT_NEAR((integral<Bound<K, 2>, 2>()), 1.0, 1e-10) << K::kName << " 2D";
  EXPECT_NEAR((integral<Bound<K, 3>, 3>()), 1.0, 1e-10) << K::kName << " 3D";
}

template <class B>
void check_derivatives() {
  const double eps = 1e-6;
  for (double q = 0.05; q < B::kSupport; q += 0.0731) {
    const double fd = (B::f(q + eps) - B::f(q - eps)) / (2 * eps);
    // Centred difference: truncation ~ eps^2 f'''/6 plus round-off ~ 1e-16 |f| / eps; both below
    // 1e-8 relative to the kernel's scale (f(0) reaches 66 for the quintic). Kinks at integer q
    // are avoided by the grid.
    EXPECT_NEAR(B::df(q), fd, 1e-8 * std::max(1.0, std::abs(B::f(0.0)))) << "q=" << q;
    const double h = 0.7, r = q * h;
    const double fdh = (B::w(r, h + eps) - B::w(r, h - eps)) / (2 * eps);
    EXPECT_NEAR(B::dwdh(r, h), fdh, 1e-7 * std::max(1.0, std::abs(fdh))) << "q=" << q;
  }
}

}  // namespace

TEST(Kernels, CubicNormalisedInAllDimensions) { check_all_dims<Cubic>(); }
TEST(Kernels, QuinticNormalisedInAllDimensions) { check_all_dims<Quintic>(); }
TEST(Kernels, Wendland2NormalisedInAllDimensions) { check_all_dims<Wendland<2>>(); }
TEST(Kernels, Wendland4NormalisedInAllDimensions) { check_all_dims<Wendland<4>>(); }
TEST(Kernels, Wendland6NormalisedInAllDimensions) { check_all_dims<Wendland<6>>(); }

TEST(Kernels, DerivativesMatchFiniteDifferences) {
  check_derivatives<Bound<Cubic, 3>>();
  check_derivatives<Bound<Quintic, 2>>();
  check_derivatives<Bound<Wendland<2>, 3>>();
  check_derivatives<Bound<Wendland<4>, 1>>();
  check_derivatives<Bound<Wendland<6>, 3>>();
  check_derivatives<Bound<Wendland<6>, 1>>();
}

TEST(Kernels, CompactSupportAndParsing) {
  EXPECT_EQ((Bound<Quintic, 3>::w(3.0, 1.0)), 0.0);
  EXPECT_EQ((Bound<Wendland<2>, 3>::w(2.0, 1.0)), 0.0);
  EXPECT_EQ(parse_kernel("wendland2"), KernelKind::wendland2);
  EXPECT_THROW(parse_kernel("gaussian"), std::invalid_argument);
}

// The branch-free shapes the vectorised pair loops use must return the branched shapes' bits
// inside the support (the loops' results are then the same bits as before), and zero beyond it.
template <class B>
void check_flat_bits() {
  for (int k = 0; k <= 40000; ++k) {
    const double q = B::kSupport * 1.1 * k / 40000.0;
    const double f = B::f(q), f_flat = B::f_flat(q), df = B::df(q), df_flat = B::df_flat(q);
    if (q < B::kSupport) {
      ASSERT_EQ(std::memcmp(&f, &f_flat, sizeof f), 0) << "f at q = " << q;
      ASSERT_EQ(std::memcmp(&df, &df_flat, sizeof df), 0) << "df at q = " << q;
    } else {
      ASSERT_EQ(f_flat, 0.0) << q;  // +-0: added to a sum of positive terms it changes nothing
      ASSERT_EQ(df_flat, 0.0) << q;
    }
  }
  // The pieces' ends exactly, where a select and a branch could part ways.
  for (const double q : {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0})
    if (q < B::kSupport) {
      ASSERT_EQ(B::f(q), B::f_flat(q)) << q;
      ASSERT_EQ(B::df(q), B::df_flat(q)) << q;
    }
}

TEST(Kernels, BranchFreeShapesHaveTheSameBits) {
  check_flat_bits<Bound<Quintic, 1>>();
  check_flat_bits<Bound<Quintic, 3>>();
  check_flat_bits<Bound<Wendland<2>, 1>>();
  check_flat_bits<Bound<Wendland<2>, 3>>();
  check_flat_bits<Bound<Wendland<4>, 2>>();
  check_flat_bits<Bound<Wendland<6>, 3>>();
  check_flat_bits<Bound<Cubic, 2>>();
}
