// Proof that the timestep limiter matters: a small 3D Sedov blast with individual timesteps keeps
// its energy with the limiter and visibly loses it without (the shock runs into sleeping gas); and
// that the limiter's audit finds it keeping its promise, and not when it allows one bin more.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/driver/conserved.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

struct SedovRun {
  double energy_drift;
  LimiterAudit audit;
};

SedovRun sedov_run(bool limiter, bool slack = false) {
  Simulation<3> sim;
  sim.audit_limiter = 64;
  sim.defects.limiter_slack = slack;
  sim.box.lo = Vec<3>::Constant(-0.5);
  sim.box.hi = Vec<3>::Constant(0.5);
  sim.box.periodic.fill(true);
  const int n = 14;
  test_util::fill_lattice(sim.particles, sim.box, n, 1.0, 1.2, 1.5e-6);
  const double dx = 1.0 / n, r_dep = 3.0 * dx;
  double wsum = 0.0;
  std::vector<double> w(sim.particles.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double q = sim.particles.pos[i].norm() / r_dep;
    w[i] = q < 1.0 ? std::pow(1.0 - q, 3) : 0.0;
    wsum += sim.particles.mass[i] * w[i];
    sim.particles.alpha[i] = 1.0;
  }
  for (std::size_t i = 0; i < w.size(); ++i) sim.particles.u[i] += w[i] / wsum;  // E = 1
  sim.hydro.h_fact = 1.2;
  sim.integrator.individual_timesteps = true;
  sim.integrator.limiter = limiter;
  sim.initialise();
  const double e0 = conserved_totals(sim.particles).total_energy();
  while (sim.time < 0.04 * (1 - 1e-12)) sim.step(0.04 - sim.time);
  return {std::abs(conserved_totals(sim.particles).total_energy() / e0 - 1.0), sim.limiter_audit};
}

double sedov_energy_drift(bool limiter) { return sedov_run(limiter).energy_drift; }

}  // namespace

TEST(SedovLimiter, BlastKeepsItsEnergyOnlyWithTheLimiter) {
  const double with = sedov_energy_drift(true), without = sedov_energy_drift(false);
  std::printf("Sedov 14^3 energy drift: limiter %.3e, no limiter %.3e\n", with, without);
  // Measured 5.3e-4 with and 2.0e-2 without at 14^3 (3.1e-4 and 0.38 at 24^3, problems/sedov_blast).
  EXPECT_LT(with, 2e-3);
  EXPECT_GT(without, 1e-2);
  EXPECT_GT(without / with, 10.0);
}

TEST(SedovLimiter, AuditFindsThePromiseKeptAndBrokenByOneBinOfSlack) {
  const SedovRun kept = sedov_run(true), slack = sedov_run(true, true);
  EXPECT_GT(kept.audit.checked, 1000);
  EXPECT_EQ(kept.audit.violations, 0) << "first: particle " << kept.audit.first_id << " gap " << kept.audit.first_gap;
  EXPECT_GT(slack.audit.violations, 0);
  EXPECT_EQ(std::abs(slack.audit.first_gap), 3);  // the limiter states 2 (factor 4) and allowed 3
}
