// Gas and point masses in one Simulation: momentum and angular momentum through whole runs with
// accretion (global steps) and with individual timesteps, the accretion time series against the
// point masses' ledger, and restart bit-identity with point masses, accretion and individual
// timesteps.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "solver/driver/conserved.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/physics/accretion.hpp"
#include "solver/physics/orbits.hpp"

using namespace aprsph;

namespace {

const double kPi = std::acos(-1.0);

struct SceneOptions {
  bool pressure = true;     // isothermal c_s = 0.05 and AV; off: cold and inviscid (gravity only)
  bool accrete = true;      // accretion radius 0.25 on both stars
  bool individual = false;  // individual timesteps
};

// An eccentric binary (q = 0.5, a = 1, e = 0.3) inside a random 2D annulus 1.4 < R < 3 whose gas
// orbits at 0.6-1.0 of the Keplerian speed about the total mass, so some of it falls in.
Simulation<2> binary_in_gas(const SceneOptions& o) {
  Simulation<2> sim;
  const TwoBodyState b = binary_orbit(1.0, 0.5, 1.0, 0.3, 0.4);
  for (int body : {1, 2}) {
    PointMassSpec<2> s;
    s.pos = b.x<2>(body);
    s.vel = b.v<2>(body);
    s.mass = body == 1 ? b.m1 : b.m2;
    s.softening = 0.05;
    s.r_acc = o.accrete ? 0.25 : 0.0;
    s.r_acc_inner = o.accrete ? 0.05 : 0.0;
    sim.add_point_mass(s);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt(1.4 * 1.4 + u(rng) * (9.0 - 1.4 * 1.4)), phi = 2 * kPi * u(rng);
    const Vec<2> x(r * std::cos(phi), r * std::sin(phi));
    const double v = (0.6 + 0.4 * u(rng)) / std::sqrt(r);
    sim.particles.append(x, Vec<2>(-v * std::sin(phi), v * std::cos(phi)), 1e-5, 0.15, 0.0);
  }
  sim.hydro.eos.kind = Eos::Kind::isothermal;
  sim.hydro.eos.cs_iso = o.pressure ? 0.05 : 1e-12;
  sim.hydro.alpha_max = o.pressure ? 0.5 : 0.0;
  sim.hydro.beta = o.pressure ? 2.0 : 0.0;
  sim.hydro.viscosity_switch = false;
  sim.hydro.h_fact = 1.0;
  sim.integrator.individual_timesteps = o.individual;
  if (o.accrete) sim.add_module(std::make_unique<Accretion<2>>());
  return sim;
}

Conserved totals(const Simulation<2>& sim) { return conserved_totals(sim.particles, sim.point_masses, sim.gravity); }

// |change of momentum| / sum m |v| and |change of L_z| / sum m |x||v| between two totals.
double momentum_error(const Conserved& a, const Conserved& b) {
  return std::hypot(b.momentum[0] - a.momentum[0], b.momentum[1] - a.momentum[1]) / a.momentum_scale;
}
double angular_error(const Conserved& a, const Conserved& b) {
  return std::abs(b.angular_momentum[2] - a.angular_momentum[2]) / a.angular_scale;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

// Global steps, pressure, viscosity and accretion: every exchange (pressure and viscous pairs,
// gravity mirrored on the point masses, accretion onto them) conserves momentum and angular
// momentum to round-off, and the accretion series adds up to the point masses' accreted mass.
TEST(SimulationPointMasses, GlobalStepsConserveThroughAccretion) {
  auto sim = binary_in_gas({});
  sim.initialise();
  const Conserved c0 = totals(sim);
  for (int s = 0; s < 300; ++s) sim.step();
  const Conserved c1 = totals(sim);
  const auto& pm = sim.point_masses;
  ASSERT_GT(pm.n_accreted[0] + pm.n_accreted[1], 20u);  // the test sees accretion (measured 101)
  EXPECT_EQ(sim.particles.size() + pm.n_accreted[0] + pm.n_accreted[1], 600u);
  // Round-off: ~1e-16 per exchange over 300 steps of 600 particles (measured 6e-16 and 3e-16;
  // without the accreted particle's force handed to the point mass, 3e-6 and 1.4e-5).
  EXPECT_LT(momentum_error(c0, c1), 1e-14);
  EXPECT_LT(angular_error(c0, c1), 1e-14);
  EXPECT_LT(std::abs(c1.mass / c0.mass - 1.0), 1e-14);  // one rounding per accretion
  const auto* acc = dynamic_cast<const Accretion<2>*>(sim.modules()[0].get());
  ASSERT_NE(acc, nullptr);
  double dm[2] = {0.0, 0.0};
  for (const auto& r : acc->rows()) dm[r.id == pm.id[0] ? 0 : 1] += r.dm_step;
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(dm[k], pm.accreted_mass[k], 1e-15) << "point mass " << k;
}

// Individual timesteps, gravity only (cold, inviscid gas): the mirrored kicks keep the momentum of
// gas plus point masses to round-off although every particle steps at its own rate and the point
// masses subcycle, and the angular momentum too while no particle is woken. A wake-up corrects a
// sleeper's kick after the fact; its mirror uses the pulls of the original kick (positions at that
// sync point), leaving an O(elapsed^2) angular momentum error: measured 2.2e-8 over six blocks
// (3.3e-5 with the pulls taken at the present positions instead).
TEST(SimulationPointMasses, IndividualTimestepsConserveTheGravityExchange) {
  for (bool limiter : {false, true}) {
    SceneOptions o;
    o.pressure = false;
    o.accrete = false;
    o.individual = true;
    auto sim = binary_in_gas(o);
    sim.integrator.limiter = limiter;
    sim.initialise();
    const Conserved c0 = totals(sim);
    for (int s = 0; s < 6; ++s) sim.step();
    const Conserved c1 = totals(sim);
    ASSERT_GT(sim.timers.counts["max_bin"], 4);  // several bins in use
    EXPECT_LT(momentum_error(c0, c1), 1e-14) << "limiter " << limiter;
    if (!limiter) {
      EXPECT_LT(angular_error(c0, c1), 1e-14);
      continue;
    }
    ASSERT_GT(sim.timers.counts["woken"], 0);  // the limiter woke particles
    EXPECT_LT(angular_error(c0, c1), 1e-7);
  }
}

TEST(SimulationPointMasses, RestartWithAccretionAndIndividualTimestepsIsBitIdentical) {
  const auto dir = std::filesystem::temp_directory_path() / "aprsph_restart_point_masses";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "mid.h5").string();
  SceneOptions o;
  o.individual = true;
  auto full = binary_in_gas(o);
  full.initialise();
  for (int s = 0; s < 16; ++s) full.step();

  auto first = binary_in_gas(o);
  first.initialise();
  for (int s = 0; s < 8; ++s) first.step();
  SnapshotMeta meta;
  for (const auto& m : first.modules()) m->save_state(meta.module_state);
  write_snapshot(file, first, meta);
  Simulation<2> second;
  second.hydro = first.hydro;
  second.gravity = first.gravity;
  second.integrator = first.integrator;
  const SnapshotMeta stored = read_snapshot(file, second);
  second.add_module(std::make_unique<Accretion<2>>());
  for (auto& m : second.modules()) m->load_state(stored.module_state);
  second.prepare_restart();
  for (int s = 0; s < 8; ++s) second.step();
  EXPECT_EQ(second.time, full.time);
  const auto &a = second.particles, &b = full.particles;
  EXPECT_TRUE(same_bits(a.pos, b.pos) && same_bits(a.vel, b.vel) && same_bits(a.acc, b.acc) && same_bits(a.id, b.id));
  const auto &pa = second.point_masses, &pb = full.point_masses;
  EXPECT_TRUE(same_bits(pa.pos, pb.pos) && same_bits(pa.vel, pb.vel) && same_bits(pa.mass, pb.mass) &&
              same_bits(pa.spin, pb.spin) && same_bits(pa.accreted_mass, pb.accreted_mass));
  EXPECT_GT(pb.n_accreted[0] + pb.n_accreted[1], 0u);
  EXPECT_EQ(second.modules()[0]->energy_removed(), full.modules()[0]->energy_removed());
  std::filesystem::remove_all(dir);
}
