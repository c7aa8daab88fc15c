// The size check before a run: every problem's particle estimate against the particles its set-up
// really builds (and, with APR, holds after the first refinement), the refusal beyond a memory
// limit with the estimate in the message, and the --max-memory sizes.
#include <gtest/gtest.h>

#include "solver/core/error.hpp"
#include "verification/registry.hpp"
#include "verification/runner/common_params.hpp"
#include "verification/runner/run_loop.hpp"
#include "verification/runner/size_check.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/frame_twin.hpp"
#include "verification/setup/rest_twin.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

template <int D>
const SceneFns<D>& fns_of(const Problem& p) {
  if constexpr (D == 1) return p.d1;
  else if constexpr (D == 2) return p.d2;
  else return p.d3;
}

// Particles of the run and of a twin stepped beside it (sound_wave with APR, galilean_invariance).
template <int D>
double held(const Simulation<D>& sim) {
  const RestTwin<D>* twin = find_module<RestTwin>(sim);
  const FrameTwin<D>* frame = find_module<FrameTwin>(sim);
  return static_cast<double>(sim.particles.size() + (twin ? twin->at(sim.time).particles.size() : 0) +
                             (frame ? frame->rest_at(sim.time).particles.size() : 0));
}

// Particles the set-up builds and, after `steps` steps (APR splits before each), the most held.
template <int D>
std::pair<double, double> built(const Problem& problem, const ParamSet& ps, int steps) {
  Simulation<D> sim;
  sim.hydro = hydro_config_from(ps);
  sim.integrator = integrator_config_from(ps);
  fns_of<D>(problem).setup(ps, sim, true);
  const double n0 = held(sim);
  double peak = n0;
  sim.initialise();
  for (int s = 0; s < steps; ++s) {
    sim.step();
    peak = std::max(peak, held(sim));
  }
  return {n0, peak};
}

std::pair<double, double> built(const Problem& problem, const ParamSet& ps, int dim, int steps) {
  if (dim == 1) return built<1>(problem, ps, steps);
  if (dim == 2) return built<2>(problem, ps, steps);
  return built<3>(problem, ps, steps);
}

}  // namespace

TEST(SizeCheck, EstimatesBoundWhatTheSetUpBuilds) {
  for (const auto& problem : all_problems()) {
    ASSERT_TRUE(problem.particle_estimate) << problem.name << " declares no particle estimate";
    for (int dim : problem.dims) {
      for (bool apr : {false, true}) {
        ParamSet ps = problem_params(problem);
        if (apr && !ps.has("apr.levels")) continue;
        ps.set_override("dim=" + std::to_string(dim));
        if (ps.has("nx")) {
          // A small lattice, unless the problem refuses it (mixed_h_contact: whole lattice rows).
          ParamSet small = ps;
          small.set_override("nx=" + std::to_string(dim == 3 ? 12 : 24));
          try {
            problem.particle_estimate(small, dim);
            ps = small;
          } catch (const InputError&) {
          }
        }
        if (ps.has("apr.levels")) ps.set_override(apr ? "apr.levels=1" : "apr.levels=0");
        resolve_run_defaults(problem, ps);  // the dimension defaults, as a run applies them
        const double estimate = problem.particle_estimate(ps, dim);
        const auto [n0, peak] = built(problem, ps, dim, apr ? 2 : 0);
        const std::string what = problem.name + " " + std::to_string(dim) + "D" + (apr ? " APR" : "");
        // Without APR the lattices are counted exactly; with it, the bound must hold and stay
        // within a small factor of what refinement makes (the zone's ball against its box).
        if (!apr) {
          EXPECT_EQ(estimate, n0) << what;
        }
        EXPECT_GE(estimate, peak) << what;
        if (apr) {
          EXPECT_LE(estimate, 4.0 * peak) << what << ": built " << n0 << ", peak " << peak;
          std::printf("%-16s %dD APR: estimate %g, peak %g (%.2f)\n", problem.name.c_str(), dim, estimate, peak,
                      estimate / peak);
        }
      }
    }
  }
}

TEST(SizeCheck, RefusesBeyondTheLimitWithTheEstimate) {
  const Problem& sod = find_problem("sod_shock");
  ParamSet ps = problem_params(sod);
  ps.set_override("dim=3");
  ps.set_override("nx=2000");
  const SizeEstimate e = estimate_run_size(sod, ps, 0.0);
  EXPECT_GT(e.particles, 1e8);
  try {
    check_run_size(e, 1024.0 * 1024 * 1024);
    ADD_FAILURE() << "a run of " << e.particles << " particles passed a 1 GiB limit";
  } catch (const InputError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("particles and"), std::string::npos) << m;
    EXPECT_NE(m.find("more than the 1.0 GiB allowed by --max-memory"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(check_run_size(e, -1.0));  // no limit
  ps.set_override("nx=100000");
  EXPECT_THROW(check_run_size(estimate_run_size(sod, ps, 0.0), -1.0), InputError);  // beyond int indices
  // A snapshot's count counts too.
  ps.set_override("nx=8");
  EXPECT_EQ(estimate_run_size(sod, ps, 5e6).particles, 5e6);
}

TEST(SizeCheck, MemorySizes) {
  EXPECT_EQ(parse_memory_size("8G"), 8.0 * 1024 * 1024 * 1024);
  EXPECT_EQ(parse_memory_size("512M"), 512.0 * 1024 * 1024);
  EXPECT_EQ(parse_memory_size("1.5T"), 1.5 * 1024 * 1024 * 1024 * 1024);
  EXPECT_EQ(parse_memory_size("4096"), 4096.0);
  EXPECT_EQ(parse_memory_size("none"), -1.0);
  for (const char* bad : {"", "G", "-1G", "8X", "nan", "1e999"}) EXPECT_THROW(parse_memory_size(bad), InputError) << bad;
  EXPECT_GT(available_memory_bytes(), 0.0);
  EXPECT_EQ(format_bytes(1.5 * 1024 * 1024 * 1024), "1.5 GiB");
}
