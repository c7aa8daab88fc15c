// The catalogue: one problem per file in problems/, and every check is well formed (a run that
// exists in its tier, a why, and at least one defect it is shown to catch, or, on a run kept to
// fail, a twin check that is).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "verification/registry.hpp"
#include "verification/runner/run_loop.hpp"
#include "verification/setup/apr_params.hpp"

using namespace aprsph;
using namespace aprsph::verification;

TEST(Registry, MatchesProblemFiles) {
  std::set<std::string> on_disk;
  for (const auto& e : std::filesystem::directory_iterator(APRSPH_PROBLEMS_DIR))
    if (e.path().extension() == ".cpp") on_disk.insert(e.path().stem().string());
  const std::set<std::string> generated(problem_file_stems().begin(), problem_file_stems().end());
  std::set<std::string> names;
  for (const auto& p : all_problems()) names.insert(p.name);
  EXPECT_EQ(on_disk, generated) << "re-run cmake: the generated index is stale";
  EXPECT_EQ(on_disk, names) << "a problem's name must equal its file stem";
  EXPECT_EQ(names.size(), all_problems().size()) << "duplicate problem names";
}

TEST(Registry, EveryCheckIsWellFormed) {
  for (const auto& p : all_problems()) {
    EXPECT_FALSE(p.summary.empty()) << p.name;
    for (Tier t : {Tier::smoke, Tier::standard, Tier::full}) {
      const auto runs = p.runs(t);
      EXPECT_FALSE(runs.empty()) << p.name << " has no runs in tier " << tier_name(t);
      std::set<std::string> labels, kept_failing;
      for (const auto& r : runs) EXPECT_TRUE(labels.insert(r.label).second) << p.name << " duplicate " << r.label;
      for (const auto& r : runs)
        if (r.expect_failure) kept_failing.insert(r.label);
      for (const auto& c : p.checks) {
        if (std::find(c.tiers.begin(), c.tiers.end(), t) == c.tiers.end()) continue;
        EXPECT_FALSE(c.why.empty()) << p.name << "/" << c.name;
        if (kept_failing.count(c.run)) {
          // It must fail (what a missing ingredient costs), so it claims nothing; its twin on a run
          // not kept to fail, same metric and bound, is the one shown to fail on a defect.
          EXPECT_TRUE(c.catches.empty()) << p.name << "/" << c.name << " is on a run kept to fail and claims a defect";
          const bool twin = std::any_of(p.checks.begin(), p.checks.end(), [&](const Check& o) {
            return !o.run.empty() && !kept_failing.count(o.run) && o.metric == c.metric && o.kind == c.kind &&
                   o.threshold == c.threshold && !o.catches.empty() &&
                   std::find(o.tiers.begin(), o.tiers.end(), t) != o.tiers.end();
          });
          EXPECT_TRUE(twin) << p.name << "/" << c.name << " has no twin check, same metric and bound, on a run not kept to fail";
          continue;
        }
        EXPECT_FALSE(c.catches.empty()) << p.name << "/" << c.name << " is not shown to fail on any defect";
        if (c.run.empty()) {
          const bool fitted = std::any_of(p.convergence.begin(), p.convergence.end(),
                                          [&](const ConvergenceSpec& s) { return s.name == c.metric; });
          EXPECT_TRUE(fitted) << p.name << "/" << c.name << ": no convergence fit named " << c.metric;
        } else {
          EXPECT_TRUE(labels.count(c.run)) << p.name << "/" << c.name << ": run " << c.run << " not in tier "
                                           << tier_name(t);
        }
      }
    }
  }
}

TEST(Registry, EveryRunsOverridesAreValidParameters) {
  for (const auto& p : all_problems())
    for (Tier t : {Tier::smoke, Tier::standard, Tier::full})
      for (const auto& r : p.runs(t)) {
        ParamSet params = problem_params(p);
        for (const auto& o : r.overrides) EXPECT_NO_THROW(params.set_override(o)) << p.name << "/" << r.label;
        EXPECT_NO_THROW(params.validate()) << p.name << "/" << r.label;
      }
}

TEST(Registry, UnknownProblemIsAnInputError) { EXPECT_THROW(find_problem("no_such_problem"), std::exception); }

namespace {
// The value of the boolean parameter `name` of apr_static_box after `overrides` and
// resolve_apr_defaults, as execute_run sees it.
bool resolved_flag(const std::string& name, const std::vector<std::string>& overrides) {
  ParamSet params = problem_params(find_problem("apr_static_box"));
  for (const auto& o : overrides) params.set_override(o);
  resolve_apr_defaults(params);
  return params.boolean(name);
}
}  // namespace

// Nested shells keep the mass-based h the h ramp needs, as one level does; a user's choice wins.
TEST(Registry, NestedShellsKeepMassBasedH) {
  auto resolved = [](std::vector<std::string> o) { return resolved_flag("number_density_h", o); };
  EXPECT_FALSE(resolved({"apr.levels=1"}));
  EXPECT_FALSE(resolved({"apr.levels=3"}));
  EXPECT_TRUE(resolved({"apr.levels=3", "number_density_h=true"}));
  EXPECT_TRUE(resolved({"apr.levels=1", "number_density_h=true"}));
}

// The peak gradient is the 1D default of APR problems only.
TEST(Registry, PeakGradientIsTheOneDimensionalDefault) {
  auto resolved = [](std::vector<std::string> o) { return resolved_flag("peak_gradient", o); };
  EXPECT_TRUE(resolved({"dim=1"}));
  EXPECT_FALSE(resolved({"dim=2"}));
  EXPECT_FALSE(resolved({"dim=1", "peak_gradient=false"}));
  EXPECT_TRUE(resolved({"dim=3", "peak_gradient=true"}));
  EXPECT_FALSE(resolved({"dim=1", "apr.levels=3", "peak_gradient=false"}));
}
