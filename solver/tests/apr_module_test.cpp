// Tests of Apr<D> (apr.hpp) as a StepModule: a refined region moving through a hydro run in a periodic box.
#include <gtest/gtest.h>

#include <random>

#include "solver/apr/apr.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

TEST(Apr, RunsInsideSimulationSteps) {
  Simulation<3> sim;
  sim.box.periodic = {true, true, true};
  test_util::fill_lattice(sim.particles, sim.box, 10, 1.0, 1.2, 1.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : sim.particles.vel) v = 0.05 * Vec<3>(u(rng), u(rng), u(rng));
  sim.hydro.h_fact = 1.2;
  AprConfig<3> cfg;
  AprRegion<3> r;
  r.kind = RegionKind::moving;
  r.centre = Vec<3>(0.3, 0.5, 0.5);
  r.velocity = Vec<3>(2.0, 0.0, 0.0);
  r.inner_radius = 0.2;
  r.shell_width = 0.1;
  r.levels = 1;
  cfg.regions.push_back(r);
  auto apr = std::make_unique<Apr<3>>(cfg);
  Apr<3>* module = apr.get();
  sim.add_module(std::move(apr));
  sim.initialise();
  const AprTotals a = apr_totals(sim.particles);
  const std::size_t n0 = sim.particles.size();
  for (int s = 0; s < 8; ++s) sim.step();
  const auto& series = module->ledger();
  ASSERT_EQ(series.entries().size(), 8u);
  EXPECT_GT(series.totals().splits, 0);
  EXPECT_GT(sim.particles.size(), n0);
  long counted = 0;
  for (long c : series.entries().back().n_level) counted += c;
  EXPECT_EQ(counted, static_cast<long>(sim.particles.size()));  // the step itself adds or removes none
  EXPECT_EQ(std::string(module->name()), "apr");
  EXPECT_GT(sim.timers.seconds.at("apr"), 0.0);
  // Mass is untouched by hydro and by APR; momentum by both to round-off.
  const AprTotals b = apr_totals(sim.particles);
  EXPECT_NEAR(b.mass, a.mass, 1e-14 * a.mass);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.momentum[k], a.momentum[k], 1e-12 * a.momentum_scale);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) ASSERT_TRUE(std::isfinite(sim.particles.rho[i]));
}

// Children three levels down (h / 8 in 1D) must not take their parent's step: the first step after
// the split is bounded by the children's own Courant time, with global and individual timesteps.
TEST(Apr, NewChildrenBoundTheirFirstStep) {
  for (bool individual : {false, true}) {
    Simulation<1> sim;
    sim.box.periodic = {true};
    test_util::fill_lattice(sim.particles, sim.box, 64, 1.0, 1.0, 1.0);
    sim.integrator.individual_timesteps = individual;
    AprConfig<1> cfg;
    AprRegion<1> r;
    r.centre = Vec<1>(0.5);
    r.inner_radius = 0.2;
    r.shell_width = 0.1;
    r.levels = 3;
    cfg.regions.push_back(r);
    cfg.split_nn_factor = 0.5;
    cfg.split_h_factor = 1.0;
    sim.add_module(std::make_unique<Apr<1>>(cfg));
    sim.initialise();
    const double dt_parent = sim.dt_next;
    double h_min = INFINITY;
    const double dt = sim.step();
    for (double h : sim.particles.h) h_min = std::min(h_min, h);
    double c = sim.hydro.eos.sound_speed(sim.particles.rho[0], sim.particles.u[0]);
    // Global: the step itself; individual: the shortest substep of the block.
    const double taken = individual ? dt / std::pow(2.0, sim.timers.counts["max_bin"]) : dt;
    EXPECT_LE(taken, sim.hydro.c_courant * 2.0 * h_min / c) << "individual=" << individual;
    EXPECT_LT(taken, 0.25 * dt_parent) << "individual=" << individual;
  }
}
