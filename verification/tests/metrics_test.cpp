// Metrics on synthetic data with known answers: norms, order fits, blip statistics, Fourier modes,
// and the check semantics.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "verification/metrics/apr_blip.hpp"
#include "verification/metrics/blip.hpp"
#include "verification/metrics/convergence.hpp"
#include "verification/metrics/fourier.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/metrics/wave_split.hpp"
#include "verification/runner/verify.hpp"

using namespace aprsph::verification;

TEST(Norms, KnownValuesMaskAndWeights) {
  const std::vector<double> v{1, 2, 3, 4}, ref{1, 1, 1, 1};
  const Norms n = error_norms(v, ref);
  EXPECT_DOUBLE_EQ(n.l1, 1.5);                    // (0+1+2+3)/4
  EXPECT_DOUBLE_EQ(n.l2, std::sqrt(14.0 / 4.0));  // (0+1+4+9)/4
  EXPECT_DOUBLE_EQ(n.linf, 3.0);
  const Norms masked = error_norms(v, ref, {0, 1, 1, 0});
  EXPECT_DOUBLE_EQ(masked.l1, 1.5);
  EXPECT_EQ(masked.count, 2);
  const Norms weighted = error_norms(v, ref, {}, {1, 1, 1, 5});
  EXPECT_DOUBLE_EQ(weighted.l1, (0 + 1 + 2 + 15) / 8.0);
}

TEST(Convergence, RecoversKnownOrderWithUncertainty) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> res, err;
  for (double n : {16.0, 32.0, 64.0, 128.0, 256.0}) {
    res.push_back(n);
    err.push_back(3.0 * std::pow(n, -2.0) * std::exp(noise(rng)));
  }
  const OrderFit f = fit_order(res, err);
  EXPECT_NEAR(f.order, 2.0, 3 * f.sigma + 1e-12);
  EXPECT_GT(f.sigma, 0.0);
  EXPECT_LT(f.sigma, 0.05);
  const OrderFit exact = fit_order({10, 20}, {1e-2, 2.5e-3});
  EXPECT_NEAR(exact.order, 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(exact.sigma));
  EXPECT_TRUE(std::isnan(fit_order({10}, {1}).order));
}

TEST(Blip, SeparatesBandFromBackground) {
  // Particles on a line; a boundary at 0.5 with band 0.05; a 5% bump in the band, 0.1% noise outside.
  std::vector<double> delta, dist, band;
  for (int i = 0; i < 1000; ++i) {
    const double x = (i + 0.5) / 1000;
    dist.push_back(std::abs(x - 0.5));
    band.push_back(0.05);
    delta.push_back(std::abs(x - 0.5) <= 0.05 ? 0.05 : (i % 2 ? 1e-3 : -1e-3));
  }
  const BlipStats b = blip_stats(delta, dist, band);
  EXPECT_DOUBLE_EQ(b.blip_max, 0.05);
  EXPECT_DOUBLE_EQ(b.blip_rms, 0.05);
  EXPECT_NEAR(b.background_rms, 1e-3, 1e-15);
  EXPECT_EQ(b.band_count, 100);
  EXPECT_NEAR(b.ratio(), 50.0, 1e-9);
}

// Shells about the centre, through the periodic edge: the largest |mean| wins over a larger single
// particle in a fuller shell, fixed particles and declined references are left out.
TEST(Blip, ShellMeanPeakAveragesEachShell) {
  aprsph::ParticleSet<2> p;
  aprsph::Box<2> box;
  box.lo = aprsph::Vec<2>::Zero();
  box.hi = aprsph::Vec<2>::Ones();
  box.periodic.fill(true);
  const aprsph::Vec<2> c(0.05, 0.5);
  auto add = [&](double x, double y, double rho, bool fixed = false) {
    p.append(aprsph::Vec<2>(x, y), aprsph::Vec<2>::Zero(), 1.0, 0.01, 1.0);
    p.rho.back() = rho;
    p.fixed.back() = fixed;
  };
  add(0.075, 0.5, 1.02);  // shell 0 (r = 0.025): mean +0.02
  add(0.05, 0.475, 0.98);  // shell 0: the mean goes to 0
  add(0.925, 0.5, 1.06);  // shell 2 (r = 0.125 through the edge): +0.06 with the next
  add(0.05, 0.375, 0.98);  // shell 2: (0.06 - 0.02) / 2 = 0.02
  add(0.05, 0.675, 1.03);  // shell 3 (r = 0.175): +0.03 alone, the peak
  add(0.05, 0.85, 2.0, true);  // fixed: ignored
  add(0.5, 0.5, 5.0);  // declined by the reference: ignored
  const DensityRef<2> ref = [](const aprsph::Vec<2>& x, double) { return x[0] > 0.4 && x[0] < 0.6 ? NAN : 1.0; };
  const ShellMean s = shell_mean_peak<2>(p, box, c, 0.05, ref, 0.0);
  EXPECT_NEAR(s.peak, 0.03, 1e-12);
  EXPECT_NEAR(s.radius, 0.15, 1e-12);
}

TEST(Fourier, RecoversAmplitudeAndPhaseOfBinnedCosine) {
  std::vector<double> x, f;
  const double two_pi = 2 * M_PI;
  for (int i = 0; i < 4096; ++i) {
    const double xi = (i + 0.37) / 4096;
    x.push_back(xi);
    f.push_back(0.3 * std::cos(two_pi * 2 * xi - 0.8) + 0.01 * std::cos(two_pi * 5 * xi));
  }
  const FourierMode m = binned_mode(x, f, 0.0, 1.0, 64, 2);
  // Bin averaging of a mode-2 cosine over 64 bins damps it by sinc(pi 2/64) = 0.9984.
  const double sinc = std::sin(M_PI * 2 / 64) / (M_PI * 2 / 64);
  EXPECT_NEAR(m.amplitude, 0.3 * sinc, 1e-4);
  EXPECT_NEAR(m.phase, 0.8, 1e-3);
}

TEST(WaveSplit, SeparatesInjectedLeftGoingWave) {
  // A right-going wave of amplitude 1e-4 plus a left-going one of 3e-6 (mode 1) and a left-going
  // mode-3 wave that must not leak into mode 1, sampled at uneven particle positions. For
  // R = a cos(kx - p) and L = b cos(kx - q): drho = R + L, dv/c = R - L.
  std::vector<double> x, drho, dv;
  const double k = 2 * M_PI, a = 1e-4, b = 3e-6;
  for (int i = 0; i < 2000; ++i) {
    const double xi = (i + 0.5 + 0.3 * std::sin(7.0 * i)) / 2000;
    const double r = a * std::cos(k * xi - 0.4);
    const double l = b * std::cos(k * xi + 1.1) + 2e-5 * std::cos(3 * k * xi);
    x.push_back(xi);
    drho.push_back(r + l);
    dv.push_back(r - l);
  }
  const int nbins = 50;
  const double sinc = std::sin(M_PI / nbins) / (M_PI / nbins);  // bin averaging of mode 1
  const WaveSplit w = split_waves(x, drho, dv, 0.0, 1.0, nbins, 1);
  EXPECT_NEAR(w.right.amplitude, a * sinc, 1e-3 * a);
  EXPECT_NEAR(w.right.phase, 0.4, 1e-2);
  EXPECT_NEAR(w.left.amplitude, b * sinc, 2e-2 * b);
  EXPECT_NEAR(w.left.phase, -1.1, 2e-2);
  // A pure right-going wave has no left part beyond binning round-off.
  for (std::size_t i = 0; i < x.size(); ++i) drho[i] = dv[i] = a * std::cos(k * x[i] - 0.4);
  EXPECT_LT(split_waves(x, drho, dv, 0.0, 1.0, nbins, 1).left.amplitude, 1e-15);
}

TEST(Checks, KindsAndNaN) {
  Check c;
  c.kind = CheckKind::below;
  c.threshold = 1.0;
  EXPECT_TRUE(check_passes(c, 0.5));
  EXPECT_FALSE(check_passes(c, 1.5));
  EXPECT_FALSE(check_passes(c, NAN));
  c.kind = CheckKind::above;
  EXPECT_TRUE(check_passes(c, 1.5));
  EXPECT_FALSE(check_passes(c, 0.5));
  c.kind = CheckKind::conservation_bound;
  EXPECT_TRUE(check_passes(c, -0.5));
  EXPECT_FALSE(check_passes(c, -1.5));
  c.kind = CheckKind::near_baseline;
  c.baseline = 10.0;
  c.threshold = 0.1;
  EXPECT_TRUE(check_passes(c, 10.9));
  EXPECT_FALSE(check_passes(c, 11.1));
}
