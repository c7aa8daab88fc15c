// The run-time invariants: silent on a sound state, and each one naming the step and particle when
// its rule is broken (neighbours missed with mixed h, a density off its kernel sum, a mass off
// m0 / 2^level, a repeated ID); and the catch margin of each check kind.
#include "verification/runner/invariants.hpp"

#include <gtest/gtest.h>

#include "verification/runner/verify.hpp"
#include "verification/setup/lattice.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

// A 2D periodic box with a coarse and a fine half, equal masses: h jumps by 2 across the middle.
Simulation<2> mixed_h_box() {
  Simulation<2> sim;
  sim.box.lo = Vec<2>::Zero();
  sim.box.hi = Vec<2>(1.0, 0.5);
  sim.box.periodic.fill(true);
  sim.hydro.kernel = kernels::KernelKind::wendland2;
  sim.hydro.h_fact = 1.2;
  const double m = 1.0 / 256;
  auto fill = [&](double x0, int nx, int ny, double dx) {
    lattice_points<2>(Vec<2>(x0, 0.0), {nx, ny}, Vec<2>::Constant(dx), false, [&](const Vec<2>& x) {
      sim.particles.append(x, Vec<2>::Zero(), m, sim.hydro.h_fact * dx, 1.0);
    });
  };
  fill(0.0, 16, 16, 1.0 / 32);  // 4x the density of the coarse half
  fill(0.5, 8, 8, 1.0 / 16);
  return sim;
}

InvariantTally tally(const InvariantMonitor<2>& m, const std::string& name) { return m.tally(name); }

}  // namespace

TEST(Invariants, SilentOnASoundMixedHState) {
  Simulation<2> sim = mixed_h_box();
  sim.initialise();
  InvariantMonitor<2> monitor(sim, {1, 1000});
  monitor.after_step(sim, 0, false);
  for (const char* name : {"neighbours", "h_rho", "mass", "ids"}) {
    EXPECT_GT(tally(monitor, name).checked, 0) << name;
    EXPECT_EQ(tally(monitor, name).violations, 0) << name << ": " << tally(monitor, name).first;
  }
  Metrics m;
  monitor.add_metrics(m);
  EXPECT_EQ(m["invariant_violations"], 0.0);
  EXPECT_FALSE(m.count("invariant_checked_bins")) << "global steps: the limiter is not audited";
}

TEST(Invariants, NamePairsMissedByOpeningNodesWithTheQuerysOwnH) {
  Simulation<2> sim = mixed_h_box();
  sim.defects.neighbour_opening = true;
  sim.initialise();
  InvariantMonitor<2> monitor(sim, {1, 1000});
  monitor.after_step(sim, 0, false);
  const InvariantTally& t = tally(monitor, "neighbours");
  EXPECT_GT(t.violations, 0);
  EXPECT_NE(t.first.find("step 0"), std::string::npos) << t.first;
  EXPECT_NE(t.first.find("misses"), std::string::npos) << t.first;
}

TEST(Invariants, NameADensityOffItsKernelSumAMassOffM0AndARepeatedId) {
  Simulation<2> sim = mixed_h_box();
  sim.initialise();
  InvariantMonitor<2> monitor(sim, {1, 1000});
  sim.particles.rho[5] *= 1.001;
  sim.particles.h[5] *= std::pow(1.001, -0.5);  // still on the h_fact relation, off the kernel sum
  sim.particles.mass[7] *= 1.0 + 1e-15;
  sim.particles.id[9] = sim.particles.id[10];
  monitor.after_step(sim, 3, true);
  EXPECT_EQ(tally(monitor, "mass").violations, 1);
  EXPECT_NE(tally(monitor, "mass").first.find("particle " + std::to_string(sim.particles.id[7])), std::string::npos);
  EXPECT_EQ(tally(monitor, "ids").violations, 1);
  EXPECT_NE(tally(monitor, "ids").first.find("step 3"), std::string::npos);
  EXPECT_GE(tally(monitor, "h_rho").violations, 1);
}

TEST(Invariants, NothingCheckedIsNotAPass) {
  Simulation<2> sim = mixed_h_box();
  sim.initialise();
  InvariantMonitor<2> monitor(sim, {1, 0});  // a sample of 0 particles
  monitor.after_step(sim, 0, false);
  Metrics m;
  monitor.add_metrics(m);
  EXPECT_TRUE(std::isnan(m["invariant_violations_neighbours"]));
}

TEST(CatchMargin, IsTheValueUnderTheDefectOverTheBoundForEveryKind) {
  Check c;
  c.threshold = 0.5;
  c.kind = CheckKind::below;
  EXPECT_DOUBLE_EQ(catch_margin(c, 1.0), 2.0);
  c.kind = CheckKind::conservation_bound;
  EXPECT_DOUBLE_EQ(catch_margin(c, -1.0), 2.0);
  c.kind = CheckKind::above;
  EXPECT_DOUBLE_EQ(catch_margin(c, 0.25), 2.0);
  c.kind = CheckKind::order_at_least;
  EXPECT_DOUBLE_EQ(catch_margin(c, 0.25), 2.0);
  c.kind = CheckKind::near_baseline;
  c.baseline = 2.0;
  c.threshold = 0.1;
  EXPECT_DOUBLE_EQ(catch_margin(c, 2.4), 2.0);
  EXPECT_TRUE(std::isinf(catch_margin(c, NAN))) << "a run that failed under the defect";
  c.kind = CheckKind::conservation_bound;
  c.threshold = 0.0;
  EXPECT_TRUE(std::isinf(catch_margin(c, 3.0)));
  EXPECT_EQ(catch_margin(c, 0.0), 0.0);
}
