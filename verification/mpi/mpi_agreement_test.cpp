// A run decomposed over MPI processes against the same run in one process (ctest label mpi, run
// under mpiexec with 1, 2 and 4 processes). Every process builds the whole scene from the
// problem's setup, keeps its share (MpiDomain::take_share) and steps it; the shares are gathered by
// particle id and compared with the single-process run, which every process also steps.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "solver/mpi/mpi_domain.hpp"
#include "verification/registry.hpp"
#include "verification/runner/run_loop.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

template <int D>
ParticleSet<D> sorted_by_id(ParticleSet<D> p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  p.reorder(order);
  return p;
}

template <int D>
struct Outcome {
  // After each step: every particle, sorted by id (on rank 0 for a decomposed run), and the point
  // masses (every process holds them).
  std::vector<ParticleSet<D>> particles;
  std::vector<PointMassSet<D>> point_masses;
  std::vector<double> dts;   // each step's length
  long redone = 0;           // density passes repeated because an h outgrew the ghosts' reach
  long ghosts = 0, owned = 0, migrated = 0;  // this process's last exchange, and migrations in all
};

// `steps` global steps of `problem` with `overrides`, on one process (domain null) or decomposed.
// strip_modules: the scene's particles, point masses and settings without its step modules (a
// problem's measurement probe, which is not yet distributed).
template <int D>
Outcome<D> run(const std::string& problem, const std::vector<std::string>& overrides, int steps,
               std::shared_ptr<MpiDomain<D>> domain, bool strip_modules = false, bool all_on_root = false) {
  const Problem& pr = find_problem(problem);
  ParamSet params = problem_params(pr);
  params.set_override("dim=" + std::to_string(D));
  for (const auto& o : overrides) params.set_override(o);
  Simulation<D> scene;
  set_up_scene(pr, params, scene);
  Simulation<D> bare;
  if (strip_modules) {
    bare.particles = std::move(scene.particles);
    bare.point_masses = std::move(scene.point_masses);
    bare.gravity = scene.gravity;
    bare.box = scene.box;
    bare.hydro = scene.hydro;
    bare.integrator = scene.integrator;
    bare.dt_max = scene.dt_max;
  }
  Simulation<D>& sim = strip_modules ? bare : scene;
  if (domain) {
    // all_on_root: rank 0 starts with every particle and the others with none, so the first
    // exchange cuts the ranges and migrates nearly everything.
    if (!all_on_root) domain->take_share(sim.particles, sim.box);
    else if (world_rank() != 0) sim.particles.resize(0);
    sim.domain = domain;
  }
  sim.initialise();
  Outcome<D> out;
  for (int k = 0; k < steps; ++k) {
    out.dts.push_back(sim.step());
    out.particles.push_back(domain ? domain->gather(sim.particles) : sorted_by_id(sim.particles));
    out.point_masses.push_back(sim.point_masses);
  }
  out.redone = sim.timers.counts["ghost_reach_redone"];
  if (domain) {
    out.ghosts = domain->ghosts();
    out.owned = static_cast<long>(sim.particles.size());
    out.migrated = domain->migrated();
  }
  return out;
}

// The largest differences between two runs, particle by particle (the same ids in the same order).
struct Difference {
  double pos = 0.0, vel = 0.0, u = 0.0, rho = 0.0, h = 0.0, dt = 0.0;
  double momentum = 0.0, energy = 0.0, mass = 0.0;
  double pm_pos = 0.0, pm_vel = 0.0;  // point masses (none: 0)
  bool same_ids = true;
  double worst() const { return std::max({pos, vel, u, rho, h, dt, pm_pos, pm_vel}); }
};

// The largest differences over every particle after one step k.
template <int D>
Difference compare_step(const Outcome<D>& a, const Outcome<D>& b, std::size_t k, double length, double speed) {
  Difference d;
  const auto& p = a.particles[k];
  const auto& q = b.particles[k];
  if (p.size() != q.size() || !std::equal(p.id.begin(), p.id.end(), q.id.begin())) {
    d.same_ids = false;
    return d;
  }
  Vec<D> mom_p = Vec<D>::Zero(), mom_q = Vec<D>::Zero();
  double e_p = 0.0, e_q = 0.0, m_p = 0.0, m_q = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    d.pos = std::max(d.pos, (p.pos[i] - q.pos[i]).norm() / length);
    d.vel = std::max(d.vel, (p.vel[i] - q.vel[i]).norm() / speed);
    d.u = std::max(d.u, std::abs(p.u[i] - q.u[i]) / q.u[i]);
    d.rho = std::max(d.rho, std::abs(p.rho[i] - q.rho[i]) / q.rho[i]);
    d.h = std::max(d.h, std::abs(p.h[i] - q.h[i]) / q.h[i]);
    mom_p += p.mass[i] * p.vel[i];
    mom_q += q.mass[i] * q.vel[i];
    e_p += p.mass[i] * (0.5 * p.vel[i].squaredNorm() + p.u[i]);
    e_q += q.mass[i] * (0.5 * q.vel[i].squaredNorm() + q.u[i]);
    m_p += p.mass[i];
    m_q += q.mass[i];
  }
  d.dt = std::abs(a.dts[k] - b.dts[k]) / b.dts[k];
  double m_speed = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) m_speed += q.mass[i] * speed;
  const auto& pa = a.point_masses[k];
  const auto& pb = b.point_masses[k];
  for (std::size_t j = 0; j < pa.size() && j < pb.size(); ++j) {
    d.pm_pos = std::max(d.pm_pos, (pa.pos[j] - pb.pos[j]).norm() / length);
    d.pm_vel = std::max(d.pm_vel, (pa.vel[j] - pb.vel[j]).norm() / speed);
    mom_p += pa.mass[j] * pa.vel[j];
    mom_q += pb.mass[j] * pb.vel[j];
    m_speed += pb.mass[j] * speed;
  }
  d.momentum = (mom_p - mom_q).norm() / m_speed;
  d.energy = std::abs(e_p - e_q) / std::abs(e_q);
  d.mass = std::abs(m_p - m_q);
  return d;
}

// The largest differences over every particle and every step (rank 0; the runs took as many steps).
template <int D>
Difference compare(const Outcome<D>& a, const Outcome<D>& b, double length, double speed) {
  Difference d;
  if (a.particles.size() != b.particles.size()) {
    d.same_ids = false;
    return d;
  }
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    const Difference s = compare_step(a, b, k, length, speed);
    d.same_ids = d.same_ids && s.same_ids;
    for (auto [mine, theirs] : {std::pair{&d.pos, s.pos}, {&d.vel, s.vel}, {&d.u, s.u}, {&d.rho, s.rho}, {&d.h, s.h},
                                {&d.dt, s.dt}, {&d.momentum, s.momentum}, {&d.energy, s.energy}, {&d.mass, s.mass},
                                {&d.pm_pos, s.pm_pos}, {&d.pm_vel, s.pm_vel}})
      *mine = std::max(*mine, theirs);
  }
  return d;
}

void print(const char* what, const Difference& d) {
  if (world_rank() != 0) return;
  std::printf("%s on %d processes: max over particles and steps of |dx|/L %.3g, |dv|/c %.3g, du/u %.3g, drho/rho %.3g, "
              "dh/h %.3g, ddt/dt %.3g; totals: momentum %.3g, energy %.3g, mass %.3g\n",
              what, world_size(), d.pos, d.vel, d.u, d.rho, d.h, d.dt, d.momentum, d.energy, d.mass);
}

// 3D Sod (sod_shock, Phantom's setup: walls at the x ends, periodic in y and z), 10 800 particles,
// 30 global steps: the shock and the rarefaction have moved particles across the cuts.
const std::vector<std::string> kSod = {"nx=24", "n_snapshots=0"};
constexpr int kSodSteps = 30;
// Sod's tube is 1 long and its fastest signal about 2 (c_l = 1.18 plus the flow).
constexpr double kSodLength = 1.0, kSodSpeed = 1.0;

// The bound on any field's difference from the single-process run. Round-off only: with ghosts in
// its tree a process sums each particle's neighbours in another order, and differences of 1e-16
// grow with the steps: measured at most 6.5e-14 for Sod in 2D and 3D and the ring, 1.0e-12 for 1D
// Sod (450 steps) and 1.1e-12 for the flyby (80 steps on 4 processes), the largest over every
// particle after every step (compare). 1e-10 leaves a factor of 90
// over the largest and is still 1e6 below what ghosts left stale through the density pass give
// (StaleGhostsAreCaught: 4e-4 to 2e-2).
constexpr double kRoundOff = 1e-10;

// Sod on this many processes against one: the same particles, and fields and totals within
// round-off (the same bits on one process); shares balanced, particles migrating.
template <int D>
void expect_sod_agreement(const std::vector<std::string>& overrides, int steps) {
  const auto serial = run<D>("sod_shock", overrides, steps, nullptr);
  auto dom = std::make_shared<MpiDomain<D>>(MPI_COMM_WORLD);
  const auto parallel = run<D>("sod_shock", overrides, steps, dom);
  const long total_ghosts = all_reduce(parallel.ghosts, MPI_SUM);
  const long largest_share = all_reduce(parallel.owned, MPI_MAX);
  const long migrated = all_reduce(parallel.migrated, MPI_SUM);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, kSodLength, kSodSpeed);
  const std::string what = std::to_string(D) + "D Sod";
  print(what.c_str(), d);
  std::printf("  particles %zu, ghosts %ld (%.1f%% of the owned), largest share %ld, migrated %ld\n",
              serial.particles.back().size(), total_ghosts, 100.0 * total_ghosts / serial.particles.back().size(), largest_share,
              migrated);
  ASSERT_TRUE(d.same_ids) << "the gathered shares do not hold every particle exactly once";
  EXPECT_EQ(d.mass, 0.0);
  if (world_size() == 1) {
    // One process builds the tree over the same particles in the same order: the same bits.
    EXPECT_EQ(d.worst(), 0.0);
    EXPECT_EQ(d.energy, 0.0);
  }
  EXPECT_LE(d.worst(), kRoundOff);
  EXPECT_LE(d.momentum, kRoundOff);
  EXPECT_LE(d.energy, kRoundOff);
  // The cut holds equal counts to within one histogram bin's particles and the 5% recut threshold.
  EXPECT_LE(static_cast<double>(largest_share), 1.06 * serial.particles.back().size() / world_size() + 20);
  // In 1D on two processes the cut lies in the left state, which the rarefaction only just reaches.
  if (world_size() > 1 && (D > 1 || world_size() > 2)) {
    EXPECT_GT(migrated, 0) << "the Sod flow should carry particles across the cuts";
  }
}

TEST(MpiAgreement, Sod3dMatchesOneProcess) { expect_sod_agreement<3>(kSod, kSodSteps); }
// 1D: 576 particles, 450 steps (t = 0.24: the rarefaction has reached the middle cut); 2D: 1514
// particles, 40 steps.
TEST(MpiAgreement, Sod1dMatchesOneProcess) { expect_sod_agreement<1>({"nx=512", "n_snapshots=0"}, 450); }
TEST(MpiAgreement, Sod2dMatchesOneProcess) { expect_sod_agreement<2>({"nx=48", "n_snapshots=0"}, 40); }

// A 2D disc run without its probes and accretion (strip_modules), on this many processes against
// one: within round-off, particles migrating; the same bits on one process when `exact_alone`.
// length, speed: the scene's scales for the differences.
void expect_disc_agreement(const std::string& problem, const std::vector<std::string>& overrides, int steps,
                           double length, double speed, bool exact_alone) {
  const auto serial = run<2>(problem, overrides, steps, nullptr, true);
  auto dom = std::make_shared<MpiDomain<2>>(MPI_COMM_WORLD);
  const auto parallel = run<2>(problem, overrides, steps, dom, true);
  const long migrated = all_reduce(parallel.migrated, MPI_SUM);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, length, speed);
  print(("2D " + problem).c_str(), d);
  std::printf("  point masses %zu: |dx|/L %.3g, |dv|/c %.3g; migrated %ld\n", parallel.point_masses.back().size(), d.pm_pos,
              d.pm_vel, migrated);
  ASSERT_TRUE(d.same_ids);
  ASSERT_EQ(parallel.point_masses.back().size(), serial.point_masses.back().size());
  if (exact_alone && world_size() == 1) {
    EXPECT_EQ(d.worst(), 0.0);
  }
  EXPECT_LE(d.worst(), kRoundOff);
  EXPECT_LE(d.momentum, kRoundOff);
  EXPECT_LE(d.energy, kRoundOff);
  if (world_size() > 1) {
    EXPECT_GT(migrated, 0);
  }
}

// A cold Keplerian ring about a fixed star (keplerian_ring, 2000 particles, 60 global steps): a
// point mass's potential on every process, an open box, a locally isothermal gas, a flow that
// carries particles across the cuts all the time. The ring spans R = 0.5-2, orbital speeds up to 1.4.
TEST(MpiAgreement, KeplerianRingMatchesOneProcess) {
  expect_disc_agreement("keplerian_ring", {"disc.n=2000", "individual_timesteps=false", "n_snapshots=0"}, 60, 2.0,
                        1.0, true);
}

// A parabolic flyby of a disc (stellar_flyby, 2000 particles, 80 global steps): two live point
// masses, which every process kicks with the sum over all processes of the gas's pull, and a sound
// speed that follows both stars. The perturber starts 16 away; speeds up to about 1.6. Not the
// same bits on one process: a process sums the gas's kicks on each point mass before adding them
// to its velocity, where one process without a domain adds them chunk by chunk.
TEST(MpiAgreement, FlybyWithLivePointMassesMatchesOneProcess) {
  expect_disc_agreement("stellar_flyby", {"disc.n=2000", "n_snapshots=0"}, 80, 16.0, 1.0, false);
}

// A spreading ring (spreading_ring, 2000 particles, 40 global steps) with its physical viscosity
// and its accretion module, about a live star whose accretion radius (0.95, tests skipped inside
// 0.9) cuts into the ring: each process accretes its own gas, every process applies every event to
// the star in id order, and the accreted gas's forces are summed over the processes. The same
// particles must be accreted, the rest and the star must agree to round-off.
TEST(MpiAgreement, SpreadingRingWithViscosityAndAccretionMatchesOneProcess) {
  const std::vector<std::string> o{"ring.n=2000", "star.fixed=false", "star.r_acc=0.95", "star.r_acc_inner=0.9",
                                   "n_snapshots=0"};
  const auto serial = run<2>("spreading_ring", o, 40, nullptr);
  auto dom = std::make_shared<MpiDomain<2>>(MPI_COMM_WORLD);
  const auto parallel = run<2>("spreading_ring", o, 40, dom);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, 1.0, 1.0);
  print("2D spreading ring with accretion", d);
  std::printf("  gas left %zu of 2000 (after step 1: %zu); star |dx| %.3g, |dv| %.3g\n", serial.particles.back().size(),
              serial.particles.front().size(), d.pm_pos, d.pm_vel);
  ASSERT_TRUE(d.same_ids);
  EXPECT_LT(serial.particles.back().size(), serial.particles.front().size());  // accretion went on
  EXPECT_LE(d.worst(), kRoundOff);
  EXPECT_LE(d.momentum, kRoundOff);
  EXPECT_LE(d.energy, kRoundOff);
}

// Empty shares at the start (rank 0 holds the whole scene): the first exchange hands out the shares.
TEST(MpiAgreement, StartsFromOneProcessHoldingEverything) {
  const auto serial = run<2>("sod_shock", {"nx=48", "n_snapshots=0"}, 20, nullptr);
  auto dom = std::make_shared<MpiDomain<2>>(MPI_COMM_WORLD);
  const auto parallel = run<2>("sod_shock", {"nx=48", "n_snapshots=0"}, 20, dom, false, true);
  const long largest_share = all_reduce(parallel.owned, MPI_MAX);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, kSodLength, kSodSpeed);
  print("2D Sod from one process holding everything", d);
  ASSERT_TRUE(d.same_ids);
  EXPECT_LE(d.worst(), kRoundOff);
  EXPECT_LE(static_cast<double>(largest_share), 1.06 * serial.particles.back().size() / world_size() + 20);
}

// take_share of sets that differ between processes (one particle fewer on the last process) is
// refused on every process together, not split into shares that lose or duplicate particles.
TEST(MpiAgreement, TakeShareRefusesSetsThatDiffer) {
  const Problem& pr = find_problem("sod_shock");
  ParamSet params = problem_params(pr);
  params.set_override("dim=1");
  Simulation<1> sim;
  set_up_scene(pr, params, sim);
  if (world_size() > 1 && world_rank() == world_size() - 1) {
    std::vector<char> drop(sim.particles.size(), 0);
    drop[7] = 1;
    sim.particles.remove_if(drop);
  }
  MpiDomain<1> domain(MPI_COMM_WORLD);
  if (world_size() == 1) {
    EXPECT_NO_THROW(domain.take_share(sim.particles, sim.box));
    return;
  }
  try {
    domain.take_share(sim.particles, sim.box);
    ADD_FAILURE() << "different sets were shared out";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different particle sets"), std::string::npos) << e.what();
  }
}

// No room for h to grow: the first density pass in which an h grows must be redone with new ghosts,
// and the run must still match.
TEST(MpiAgreement, GhostReachRedoneWhenHGrows) {
  const auto serial = run<3>("sod_shock", kSod, 10, nullptr);
  auto dom = std::make_shared<MpiDomain<3>>(MPI_COMM_WORLD, 1.0);
  const auto parallel = run<3>("sod_shock", kSod, 10, dom);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, kSodLength, kSodSpeed);
  print("3D Sod, ghosts without room for h to grow", d);
  std::printf("  density passes redone: %ld\n", parallel.redone);
  ASSERT_TRUE(d.same_ids);
  if (world_size() > 1) {
    EXPECT_GT(parallel.redone, 0);
  }
  EXPECT_LE(d.worst(), kRoundOff);
}

// The comparison can fail: ghosts that keep the values they had before the density pass (their
// old h, rho and Omega in the force sums) put the run far outside the round-off bound.
TEST(MpiAgreement, StaleGhostsAreCaught) {
  if (world_size() == 1) GTEST_SKIP() << "one process has no ghosts";
  const auto serial = run<3>("sod_shock", kSod, kSodSteps, nullptr);
  auto dom = std::make_shared<MpiDomain<3>>(MPI_COMM_WORLD);
  dom->defect_stale_ghosts = true;
  const auto parallel = run<3>("sod_shock", kSod, kSodSteps, dom);
  if (world_rank() != 0) return;
  const Difference d = compare(parallel, serial, kSodLength, kSodSpeed);
  print("3D Sod with stale ghosts (planted defect)", d);
  ASSERT_TRUE(d.same_ids);
  EXPECT_GT(d.worst(), kRoundOff);
}

// What is not yet distributed is refused with an InputError naming it, before anything is stepped:
// a step module (APR), individual timesteps, a physical viscosity.
std::string refusal(const std::string& problem, const std::vector<std::string>& overrides) {
  const Problem& pr = find_problem(problem);
  ParamSet params = problem_params(pr);
  params.set_override("dim=2");
  for (const auto& o : overrides) params.set_override(o);
  Simulation<2> sim;
  set_up_scene(pr, params, sim);
  auto domain = std::make_shared<MpiDomain<2>>(MPI_COMM_WORLD);
  domain->take_share(sim.particles, sim.box);
  sim.domain = domain;
  try {
    sim.initialise();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MpiAgreement, RefusesWhatItDoesNotYetDistribute) {
  EXPECT_NE(refusal("apr_static_box", {"n_snapshots=0"}).find("step modules"), std::string::npos);
  EXPECT_NE(refusal("sod_shock", {"nx=32", "individual_timesteps=true"}).find("individual timesteps"), std::string::npos);
  EXPECT_EQ(refusal("sod_shock", {"nx=32"}), "");
}

// The bit-spreading key against the plain interleaving loop, bit by bit.
template <int D>
std::uint64_t interleaved(const std::array<std::uint64_t, D>& c) {
  std::uint64_t key = 0;
  for (int b = kMortonBitsPerAxis<D> - 1; b >= 0; --b)
    for (int k = 0; k < D; ++k) key = (key << 1) | ((c[k] >> b) & 1u);
  return key;
}
template <int D>
void expect_keys_interleave() {
  std::uint64_t state = 12345;
  for (int trial = 0; trial < 1000; ++trial) {
    std::array<std::uint64_t, D> c{};
    Vec<D> x;
    for (int k = 0; k < D; ++k) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      // The middle of one of 2^21 slabs, so that x and its cell (the slab's leading 21 bits, then
      // the bit of its half) are exact in double precision.
      const int low = kMortonBitsPerAxis<D> - 21;
      const std::uint64_t r = state >> 43;
      c[k] = (r << low) | (low > 0 ? std::uint64_t{1} << (low - 1) : 0);
      x[k] = (static_cast<double>(r) + 0.5) / static_cast<double>(std::uint64_t{1} << 21);
    }
    EXPECT_EQ(morton_key<D>(x, Vec<D>::Zero(), Vec<D>::Ones()), interleaved<D>(c));
  }
}

TEST(Morton, KeysInterleaveTheCoordinatesBits) {
  expect_keys_interleave<1>();
  expect_keys_interleave<2>();
  expect_keys_interleave<3>();
}

TEST(Morton, KeysFollowTheZCurve) {
  const Vec<2> lo(0.0, 0.0), hi(1.0, 1.0);
  // The four quadrants in Z order: (0,0) (0,1) (1,0) (1,1), x the leading bit.
  const double q[4][2] = {{0.25, 0.25}, {0.25, 0.75}, {0.75, 0.25}, {0.75, 0.75}};
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(morton_key<2>(Vec<2>(q[k][0], q[k][1]), lo, hi), morton_key<2>(Vec<2>(q[k + 1][0], q[k + 1][1]), lo, hi));
  EXPECT_EQ(morton_key<2>(Vec<2>(-1.0, -1.0), lo, hi), 0u);  // clamped
  EXPECT_EQ(morton_key<3>(Vec<3>(2.0, 2.0, 2.0), Vec<3>::Zero(), Vec<3>::Ones()),
            (std::uint64_t{1} << kMortonBits<3>) - 1);
  EXPECT_EQ(morton_bin<3>(morton_key<3>(Vec<3>(0.99, 0.99, 0.99), Vec<3>::Zero(), Vec<3>::Ones())),
            (1u << kMortonBinBits<3>) - 1);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (world_rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int rc = RUN_ALL_TESTS();
  rc = all_reduce(rc, MPI_MAX);
  MPI_Finalize();
  return rc;
}
