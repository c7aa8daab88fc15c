// Individual (block) timesteps in Simulation: second order kept on a sound wave across a graded
// lattice (several bins), agreement with global steps, conservation figures, the limiter and
// particles added by a module starting on the shortest bin, and bit-identical restart.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include "solver/driver/conserved.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/tests/test_util.hpp"

using namespace aprsph;

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kAmp = 1e-3;

// A 1D periodic sound wave (c = 1) on particles whose spacing varies smoothly by a factor 8
// (equal density, masses follow the spacing), so h and the Courant step vary by 8: three bins.
Simulation<1> graded_wave(double courant, bool individual, int n = 160, double grading = 1.5) {
  Simulation<1> sim;
  sim.box.periodic = {true};
  const double gamma = 5.0 / 3.0, rho0 = 1.0, c = 1.0;
  const double u0 = c * c / (gamma * (gamma - 1.0));
  // Number density proportional to 1/g(x), g = 2^(1.5 sin 2 pi x): invert the cumulative count.
  const int fine = 20000;
  std::vector<double> cum(fine + 1, 0.0);
  for (int k = 0; k < fine; ++k) {
    const double x = (k + 0.5) / fine;
    cum[k + 1] = cum[k] + std::pow(2.0, -grading * std::sin(kTwoPi * x)) / fine;
  }
  std::vector<double> x0(n);
  for (int q = 0; q < n; ++q) {
    const double target = (q + 0.5) / n * cum[fine];
    const int k = static_cast<int>(std::lower_bound(cum.begin(), cum.end(), target) - cum.begin()) - 1;
    x0[q] = (k + (target - cum[k]) / (cum[k + 1] - cum[k])) / fine;
  }
  for (int q = 0; q < n; ++q) {
    const double left = q > 0 ? 0.5 * (x0[q] + x0[q - 1]) : 0.5 * (x0[0] + x0[n - 1] - 1.0);
    const double right = q < n - 1 ? 0.5 * (x0[q] + x0[q + 1]) : 0.5 * (x0[n - 1] + x0[0] + 1.0);
    const double m = rho0 * (right - left);
    Vec<1> x(x0[q] - kAmp / kTwoPi * std::sin(kTwoPi * x0[q]));
    const Vec<1> v(kAmp * c * std::cos(kTwoPi * x0[q]));
    sim.particles.append(x, v, m, 1.2 * m / rho0, u0 * (1.0 + (gamma - 1.0) * kAmp * std::cos(kTwoPi * x0[q])));
    sim.box.wrap(sim.particles.pos.back());
  }
  sim.hydro.kernel = kernels::KernelKind::quintic;
  sim.hydro.h_fact = 1.2;
  sim.hydro.h_tolerance = 1e-13;
  sim.hydro.eos.gamma = gamma;
  sim.hydro.alpha_max = sim.hydro.alpha_min = 0.0;
  sim.hydro.beta = 0.0;
  sim.hydro.viscosity_switch = false;
  sim.hydro.alpha_u = 0.0;
  sim.hydro.c_courant = courant;
  sim.hydro.c_force = courant;
  sim.integrator.individual_timesteps = individual;
  return sim;
}

void run_to(Simulation<1>& sim, double t_end) {
  sim.initialise();
  while (sim.time < t_end * (1 - 1e-14)) sim.step(t_end - sim.time);
}

std::map<ParticleId, double> velocity_by_id(const Simulation<1>& sim) {
  std::map<ParticleId, double> v;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) v[sim.particles.id[i]] = sim.particles.vel[i][0];
  return v;
}

double l1_difference(const Simulation<1>& a, const Simulation<1>& ref) {
  const auto vr = velocity_by_id(ref);
  double s = 0.0;
  for (std::size_t i = 0; i < a.particles.size(); ++i) s += std::abs(a.particles.vel[i][0] - vr.at(a.particles.id[i]));
  return s / a.particles.size() / kAmp;
}

double l1_against_wave(const Simulation<1>& sim) {
  double s = 0.0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    s += std::abs(sim.particles.vel[i][0] - kAmp * std::cos(kTwoPi * (sim.particles.pos[i][0] - sim.time)));
  return s / sim.particles.size() / kAmp;
}

constexpr double kWaveTime = 0.25;

const Simulation<1>& reference_wave() {
  static Simulation<1> ref = [] {
    auto s = graded_wave(0.3 / 16, false);
    run_to(s, kWaveTime);
    return s;
  }();
  return ref;
}

}  // namespace

TEST(IndividualTimesteps, SoundWaveKeepsSecondOrderInTime) {
  const auto& ref = reference_wave();
  auto a = graded_wave(0.3, true), b = graded_wave(0.15, true);
  run_to(a, kWaveTime);
  run_to(b, kWaveTime);
  const auto bins = a.bin_counts();
  EXPECT_GE(bins.size(), 3u) << "the graded lattice must span at least three bins";
  const double ea = l1_difference(a, ref), eb = l1_difference(b, ref);
  std::printf("time error individual C=0.3: %.4e, C=0.15: %.4e, ratio %.3f, bins %zu, substeps %ld\n", ea, eb,
              ea / eb, bins.size(), a.timers.counts["substeps"]);
  // Second order: halving C divides the error by 4; 3.5 allows the rounding of dt to bins.
  EXPECT_GT(ea / eb, 3.5);
  EXPECT_LT(ea / eb, 4.6);
}

TEST(IndividualTimesteps, SoundWaveErrorMatchesGlobalSteps) {
  auto g = graded_wave(0.3, false), ind = graded_wave(0.3, true);
  run_to(g, kWaveTime);
  run_to(ind, kWaveTime);
  const double eg = l1_against_wave(g), ei = l1_against_wave(ind);
  const auto& ref = reference_wave();
  std::printf("error against the wave: global %.5e, individual %.5e (rel. diff %.2e); time error global %.3e, "
              "individual %.3e; updates global %ld, individual %ld\n",
              eg, ei, std::abs(ei / eg - 1), l1_difference(g, ref), l1_difference(ind, ref), g.particle_updates,
              ind.particle_updates);
  EXPECT_NEAR(ei / eg, 1.0, 0.05);
  EXPECT_LT(ind.particle_updates, g.particle_updates);
}

TEST(IndividualTimesteps, GlobalOptionIsUnchangedByTheNewCode) {
  // A uniform wave spans one bin, so individual steps take the global step exactly (the shortest
  // particle sets the block); results agree to round-off of the different stage order.
  auto g = graded_wave(0.3, false, 64, 0.0), ind = graded_wave(0.3, true, 64, 0.0);
  run_to(g, 0.05);
  run_to(ind, 0.05);
  EXPECT_EQ(ind.bin_counts().size(), 1u);
  EXPECT_EQ(ind.step_count, g.step_count);
  EXPECT_NEAR(l1_difference(ind, g), 0.0, 1e-9);
}

namespace {

// A 2D periodic box with a hot disc (u 100x, c_s 10x): three or more bins, a blast, and the limiter.
Simulation<2> hot_disc(bool limiter) {
  Simulation<2> sim;
  sim.box.periodic = {true, true};
  test_util::fill_lattice(sim.particles, sim.box, 48, 1.0, 1.2, 1e-2);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec<2> d = sim.particles.pos[i] - Vec<2>(0.5, 0.5);
    if (d.norm() < 0.08) sim.particles.u[i] = 1.0;
    sim.particles.alpha[i] = 1.0;
  }
  sim.hydro.h_fact = 1.2;
  sim.integrator.individual_timesteps = true;
  sim.integrator.limiter = limiter;
  return sim;
}

}  // namespace

TEST(IndividualTimesteps, ConservationOnAHotDisc) {
  auto sim = hot_disc(true);
  sim.initialise();
  const Conserved c0 = conserved_totals(sim.particles);
  double scale = c0.momentum_scale;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    scale += sim.particles.mass[i] * sim.hydro.eos.sound_speed(sim.particles.rho[i], sim.particles.u[i]);
  while (sim.time < 0.05) sim.step(0.05 - sim.time);
  const Conserved c1 = conserved_totals(sim.particles);
  const double dp = std::hypot(c1.momentum[0] - c0.momentum[0], c1.momentum[1] - c0.momentum[1]) / scale;
  const double de = std::abs(c1.total_energy() / c0.total_energy() - 1.0);
  std::printf("hot disc: bins %zu, woken %ld, substeps %ld, blocks %ld, momentum drift %.2e, energy drift %.2e\n",
              sim.bin_counts().size(), sim.timers.counts["woken"], sim.timers.counts["substeps"], sim.step_count, dp, de);
  EXPECT_EQ(c1.mass, c0.mass);  // no particle is created or lost, masses are never touched
  EXPECT_GE(sim.timers.counts["max_bin"], 3);
  EXPECT_GT(sim.timers.counts["woken"], 0);
  EXPECT_LT(dp, 1e-4);
  EXPECT_LT(de, 1e-3);
}

namespace {

// Splits one particle into two halves at the second block (a stand-in for an APR split).
class SplitOnce : public StepModule<2> {
 public:
  const char* name() const override { return "split_once"; }
  void before_step(Simulation<2>& sim) override {
    if (done && first_bins.empty()) {  // the substep after the split: the bins they were given
      for (std::size_t i = 0; i < sim.particles.size(); ++i)
        for (auto id : children)
          if (sim.particles.id[i] == id) first_bins.push_back(sim.timestep_state().bin[i]);
    }
    if (sim.step_count != 1 || done) return;
    auto& p = sim.particles;
    const std::size_t i = 0, b = p.append_copy(i);
    p.mass[i] *= 0.5;
    p.mass[b] = p.mass[i];
    p.id[i] = p.ids.take();
    p.id[b] = p.ids.take();
    p.pos[b][0] += 0.2 * p.h[i];
    children = {p.id[i], p.id[b]};
    done = true;
  }
  bool done = false;
  std::vector<ParticleId> children;
  std::vector<int> first_bins;
};

}  // namespace

TEST(IndividualTimesteps, NewParticlesStartOnTheShortestBinThenRelax) {
  auto sim = hot_disc(true);
  auto module = std::make_unique<SplitOnce>();
  SplitOnce* split = module.get();
  sim.add_module(std::move(module));
  sim.record_substeps = true;
  sim.initialise();
  sim.step();
  sim.step();
  ASSERT_TRUE(split->done);
  ASSERT_EQ(split->first_bins.size(), 2u);
  // Particle 0 sits in the cold corner (bin 0 of its own), yet its children start on the
  // deepest bin in use...
  EXPECT_GE(sim.timers.counts["max_bin"], 3);
  for (int b : split->first_bins) EXPECT_GE(b, 3);
  // ... and relax to a long bin once they are at sync points of longer bins.
  for (int s = 0; s < 3; ++s) sim.step();
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    for (auto id : split->children)
      if (sim.particles.id[i] == id) {
        EXPECT_LE(sim.timestep_state().bin[i], 1);
      }
}

namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(IndividualTimesteps, RestartIsBitIdentical) {
  // N blocks, a snapshot at the block boundary, N more blocks from it == 2N blocks in one run,
  // bit for bit, on the hot disc (several bins, the limiter waking sleepers).
  constexpr int kBlocks = 3;
  const auto dir = std::filesystem::temp_directory_path() / "aprsph_restart_individual_test";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "mid.h5").string();
  auto full = hot_disc(true);
  full.initialise();
  for (int b = 0; b < 2 * kBlocks; ++b) full.step();
  ASSERT_GE(full.bin_counts().size(), 3u);  // the case exercises several bins

  auto first = hot_disc(true);
  first.initialise();
  for (int b = 0; b < kBlocks; ++b) first.step();
  write_snapshot(file, first, SnapshotMeta{});
  Simulation<2> second;
  second.hydro = first.hydro;
  second.integrator = first.integrator;
  read_snapshot(file, second);
  second.prepare_restart();
  for (int b = 0; b < kBlocks; ++b) second.step();
  const auto& a = second.particles;
  const auto& r = full.particles;
  EXPECT_EQ(second.step_count, full.step_count);
  EXPECT_EQ(second.time, full.time);
  EXPECT_TRUE(same_bits(a.id, r.id));
  EXPECT_TRUE(same_bits(a.pos, r.pos));
  EXPECT_TRUE(same_bits(a.vel, r.vel));
  EXPECT_TRUE(same_bits(a.u, r.u));
  EXPECT_TRUE(same_bits(a.h, r.h));
  EXPECT_TRUE(same_bits(a.rho, r.rho));
  EXPECT_TRUE(same_bits(a.acc, r.acc));
  EXPECT_TRUE(same_bits(a.alpha, r.alpha));
  EXPECT_TRUE(same_bits(a.divv, r.divv));
  EXPECT_TRUE(same_bits(second.timestep_state().bin, full.timestep_state().bin));
  EXPECT_TRUE(same_bits(second.timestep_state().dt_wanted, full.timestep_state().dt_wanted));
  std::filesystem::remove_all(dir);
}
