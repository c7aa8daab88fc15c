// `aprsph verify`: runs the catalogue for a tier, fits orders, evaluates checks, writes report.json,
// calls the Python report, and returns the exit status that gates CI.
#pragma once
#include <map>
#include <set>
#include <string>
#include <vector>

#include "solver/hydro/forces.hpp"
#include "verification/problem.hpp"

namespace aprsph::verification {

struct VerifyOptions {
  Tier tier = Tier::smoke;
  std::vector<std::string> only;  // problem names; empty means all
  std::string out = "verify-out";
  int jobs = 1;
  bool report = true;      // run the Python report at the end
  bool progress = false;
  InjectedDefects defects; // test-only hook: prove that checks fail on a broken solver
  std::string defect;      // its name; when set, the verdict is "every check that catches it failed"
  // Per problem, the only runs to execute (absent: all): a defect run needs only the runs its
  // claiming checks read.
  std::map<std::string, std::set<std::string>> only_runs;
  // `--runs`: shell patterns of run labels (d2_*); empty means every run of the tier. A check that
  // reads a run left out is skipped and said to be, not failed.
  std::vector<std::string> run_patterns;
  // `--reuse`: a run whose OUT/PROBLEM/LABEL/result.json finished ok, was written by this very
  // executable (its build fingerprint) and has the same resolved parameters is read back instead of
  // run again (a long tier continued).
  bool reuse = false;
};

// Returns 0 only if every run finished and every check passed (and the report agreed).
int run_verify(const VerifyOptions& opt);

// Evaluates one check against a value (NaN fails every kind).
bool check_passes(const Check& c, double value);

// How far a value lies beyond a check's bound, as a ratio (> 1: the check fails, the catch margin of
// a defect run): value / threshold for upper bounds, threshold / value for lower bounds and orders,
// |value - baseline| / (tolerance |baseline|) near a baseline; infinite when the value is missing
// (its run failed) or a zero bound is crossed.
double catch_margin(const Check& c, double value);

// `aprsph verify --prove-checks`: reruns the tier once per defect its checks claim (OUT/defect_NAME),
// each of which must be caught by every check that claims it, and writes every claim's catch margin
// to OUT/catch_margins.json. Returns 0 only if every defect was caught by all its checks.
int prove_checks(VerifyOptions opt);

// Runs the Python report on OUT (report.md, report.html, plots); returns its exit status.
int run_report(const std::string& out);

// Catch margins below this are listed as weak by --prove-checks and the report.
constexpr double kClearMargin = 1.5;

}  // namespace aprsph::verification
