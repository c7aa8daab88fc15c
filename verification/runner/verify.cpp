// The catalogue runner behind `aprsph verify`.
#include "verification/runner/verify.hpp"

#include <omp.h>
#include <fnmatch.h>
#include <sys/utsname.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "solver/core/error.hpp"
#include "verification/metrics/convergence.hpp"
#include "verification/registry.hpp"
#include "verification/runner/python.hpp"
#include "verification/runner/run_loop.hpp"

namespace aprsph::verification {

namespace fs = std::filesystem;
using nlohmann::json;

double catch_margin(const Check& c, double v) {
  if (!std::isfinite(v)) return INFINITY;
  auto ratio = [](double num, double den) { return den > 0.0 ? num / den : (num > 0.0 ? INFINITY : 0.0); };
  switch (c.kind) {
    case CheckKind::below: return ratio(v, c.threshold);
    case CheckKind::conservation_bound: return ratio(std::abs(v), c.threshold);
    case CheckKind::above:
    case CheckKind::order_at_least: return ratio(c.threshold, v);
    case CheckKind::near_baseline: return ratio(std::abs(v - c.baseline), c.threshold * std::abs(c.baseline));
  }
  return INFINITY;
}

bool check_passes(const Check& c, double v) {
  if (!std::isfinite(v)) return false;
  switch (c.kind) {
    case CheckKind::below: return v <= c.threshold;
    case CheckKind::above: return v >= c.threshold;
    case CheckKind::order_at_least: return v >= c.threshold;
    case CheckKind::conservation_bound: return std::abs(v) <= c.threshold;
    case CheckKind::near_baseline: return std::abs(v - c.baseline) <= c.threshold * std::abs(c.baseline);
  }
  return false;
}

namespace {

bool applies(const Check& c, Tier t) { return std::find(c.tiers.begin(), c.tiers.end(), t) != c.tiers.end(); }

struct Job {
  const Problem* problem;
  RunSpec spec;
  json result;
};

json machine_info() {
  utsname u{};
  uname(&u);
  return std::string(u.machine) + " " + u.sysname + " " + u.release;
}

std::string utc_now() {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// Counts of a defect run: checks that claim the defect and failed (caught) or passed (missed).
struct DefectTally {
  int caught = 0, missed = 0;
};

// Problem-level sums of the run-time invariants over the runs that finished: violations and checks
// per invariant. Violations are NaN where nothing was checked, so a zero-violation gate cannot
// pass without having looked.
void add_invariant_sums(const std::vector<Job*>& jobs, Metrics& out) {
  const std::string viol = "invariant_violations_", seen = "invariant_checked_";
  std::map<std::string, double> violations, checked;
  for (const Job* j : jobs) {
    if (j->result["status"] != "ok" || !j->result.contains("metrics")) continue;
    for (const auto& [k, v] : j->result["metrics"].items()) {
      if (k.rfind(viol, 0) == 0) violations[k.substr(viol.size())] += v.get<double>();
      if (k.rfind(seen, 0) == 0) checked[k.substr(seen.size())] += v.get<double>();
    }
  }
  for (const auto& [name, n] : checked) {
    out[seen + name] = n;
    out[viol + name] = n > 0 ? violations[name] : NAN;
  }
}

// The first violation of each invariant a run reports, for the FAIL line.
std::string invariant_failures(const json& result) {
  std::string text;
  if (!result.contains("invariants")) return text;
  for (const auto& [name, t] : result["invariants"]["checks"].items()) {
    if (t["violations"].get<long>() == 0) continue;
    text += (text.empty() ? "" : "; ") + name + " " + std::to_string(t["violations"].get<long>()) + "x, first " +
            (t["first"].is_string() ? t["first"].get<std::string>() : std::string("?"));
  }
  return text;
}

json evaluate_problem(const Problem& p, Tier tier, const std::vector<Job*>& jobs, int& passed, int& failed,
                      const std::string& defect, DefectTally& tally, bool runs_selected) {
  json runs = json::array();
  Metrics problem_metrics;
  json conv = json::array();
  for (const auto& cs : p.convergence) {
    std::vector<double> res, err;
    for (const Job* j : jobs) {
      if (j->spec.variant != cs.variant || j->result["status"] != "ok") continue;
      const auto& m = j->result["metrics"];
      if (!m.contains(cs.metric)) continue;
      res.push_back(j->spec.resolution);
      err.push_back(m[cs.metric].get<double>());
    }
    const OrderFit f = fit_order(res, err);
    problem_metrics[cs.name] = f.order;
    problem_metrics[cs.name + "_sigma"] = f.sigma;
    conv.push_back({{"name", cs.name}, {"metric", cs.metric}, {"variant", cs.variant}, {"resolutions", res},
                    {"errors", err}, {"order", std::isfinite(f.order) ? json(f.order) : json(nullptr)},
                    {"order_sigma", std::isfinite(f.sigma) ? json(f.sigma) : json(nullptr)}});
  }
  add_invariant_sums(jobs, problem_metrics);
  for (const Job* j : jobs) {
    json r = j->result;
    r["dir"] = p.name + "/" + j->spec.label;
    r["expect_failure"] = j->spec.expect_failure;
    runs.push_back(r);
  }
  json checks = json::array();
  bool all = true;
  for (const auto& c : p.checks) {
    if (!applies(c, tier)) continue;
    // With --runs, a check on a run left out, or on the whole problem when any run was, is skipped.
    const bool ran = c.run.empty() ? jobs.size() == p.runs(tier).size()
                                   : std::any_of(jobs.begin(), jobs.end(), [&](const Job* j) { return j->spec.label == c.run; });
    if (runs_selected && !ran) {
      std::printf("SKIPPED  %-16s %-34s %-20s (--runs left %s out)\n", p.name.c_str(), c.name.c_str(),
                  c.run.empty() ? "(problem)" : c.run.c_str(), c.run.empty() ? "some of its runs" : "its run");
      continue;
    }
    double v = NAN;
    if (c.run.empty()) {
      if (problem_metrics.count(c.metric)) v = problem_metrics[c.metric];
    } else {
      for (const Job* j : jobs)
        if (j->spec.label == c.run && j->result["status"] == "ok" && j->result["metrics"].contains(c.metric))
          v = j->result["metrics"][c.metric].get<double>();
    }
    // A check on a run kept to show that it fails (RunSpec::expect_failure) states what the missing
    // ingredient costs: it must fail, and passing means the demonstration is lost.
    const bool kept_failing = !c.run.empty() && std::any_of(jobs.begin(), jobs.end(), [&](const Job* j) {
      return j->spec.label == c.run && j->spec.expect_failure;
    });
    const bool met = check_passes(c, v);
    const bool ok = kept_failing ? !met : met;
    all = all && ok;
    (ok ? passed : failed)++;
    const bool claims = !defect.empty() && std::find(c.catches.begin(), c.catches.end(), defect) != c.catches.end();
    if (claims) (ok ? tally.missed : tally.caught)++;
    json entry = {{"name", c.name}, {"metric", c.metric}, {"run", c.run}, {"kind", check_kind_name(c.kind)},
                  {"value", std::isfinite(v) ? json(v) : json(nullptr)}, {"threshold", c.threshold},
                  {"baseline", c.baseline}, {"pass", ok}, {"why", c.why}, {"catches", c.catches}};
    if (kept_failing) entry["expected_to_fail"] = true;
    const double margin = catch_margin(c, v);
    if (claims) entry["catch_margin"] = std::isfinite(margin) ? json(margin) : json("inf");
    checks.push_back(entry);
    const char* verdict = claims ? (ok ? "MISSED" : "CAUGHT") : kept_failing ? (ok ? "EXPECTED" : "FAIL") : (ok ? "PASS" : "FAIL");
    std::printf("%-8s %-16s %-34s %-20s %12.4g %-6s %10.4g", verdict,
                p.name.c_str(), c.name.c_str(), c.run.c_str(), v, check_kind_name(c.kind), c.threshold);
    if (claims) std::printf("  margin %.3g", margin);
    if (kept_failing) std::printf(ok ? "  (run kept to fail: failed as it must)" : "  (run kept to fail: this check must fail)");
    std::printf("\n");
  }
  for (const Job* j : jobs)
    if (j->result["status"] != "ok" && j->spec.expect_failure) {
      std::printf("EXPECTED %-16s run %s failed as it is kept to show: %s\n", p.name.c_str(), j->spec.label.c_str(),
                  j->result["error"].dump().c_str());
    } else if (j->result["status"] != "ok") {
      all = false;
      ++failed;
      std::printf("FAIL     %-16s run %s: %s\n", p.name.c_str(), j->spec.label.c_str(),
                  j->result["error"].dump().c_str());
    } else if (const std::string bad = invariant_failures(j->result); !bad.empty() && !j->spec.expect_failure) {
      // A run-time invariant broken anywhere in any run fails the problem (the zero-violation gate).
      all = false;
      ++failed;
      std::printf("FAIL     %-16s run %s: invariants violated: %s\n", p.name.c_str(), j->spec.label.c_str(),
                  bad.c_str());
    }
  return {{"name", p.name}, {"summary", p.summary}, {"pass", all}, {"runs", runs},
          {"convergence", conv}, {"checks", checks}, {"metrics", problem_metrics}};
}

}  // namespace

int run_report(const std::string& out) {
  if (report_package_dir().empty()) return 0;
  const int status = run_python_module("aprsph_report", {out});
  if (status != 0) std::fprintf(stderr, "error: the Python report failed or disagreed with the C++ metrics\n");
  return status;
}

namespace {

// A finished run of this very executable (its build fingerprint) with the same resolved parameters and
// no injected defect, read from DIR/result.json into result; false (and result untouched) when there is
// none, it failed, or anything differs.
bool reusable(const Problem& problem, ParamSet params, const std::string& dir, json& result) {
  const fs::path path = fs::path(dir) / "result.json";
  if (!fs::is_regular_file(path)) return false;
  json old;
  try {
    std::ifstream f(path);
    old = json::parse(f);
  } catch (const json::exception&) {
    return false;
  }
  resolve_run_defaults(problem, params);
  if (!old.is_object() || old.value("status", "") != "ok" || old.value("build", "") != build_id() ||
      build_id() == "unknown" || old.contains("injected_defect") ||
      !old.contains("parameters") || old["parameters"] != json(params.resolved_text()))
    return false;
  result = std::move(old);
  return true;
}

}  // namespace

int run_verify(const VerifyOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<const Problem*> problems;
  if (opt.only.empty()) {
    for (const auto& p : all_problems()) problems.push_back(&p);
  } else {
    for (const auto& name : opt.only) problems.push_back(&find_problem(name));
  }
  std::vector<Job> jobs;
  for (const Problem* p : problems)
    for (const auto& spec : p->runs(opt.tier)) {
      const auto wanted = opt.only_runs.find(p->name);
      if (wanted != opt.only_runs.end() && !wanted->second.count(spec.label)) continue;
      if (!opt.run_patterns.empty() &&
          std::none_of(opt.run_patterns.begin(), opt.run_patterns.end(),
                       [&](const std::string& pat) { return fnmatch(pat.c_str(), spec.label.c_str(), 0) == 0; }))
        continue;
      jobs.push_back(Job{p, spec, json()});
    }
  if (jobs.empty() && !opt.run_patterns.empty())
    throw InputError("--runs matches no run of the " + std::string(tier_name(opt.tier)) + " tier of the problems chosen");
  fs::create_directories(opt.out);
  const int n_jobs = std::max(1, opt.jobs);
  const int threads_total = omp_get_max_threads();
  std::atomic<std::size_t> next{0};
  std::mutex io;
  std::string input_error;
  auto worker = [&] {
    omp_set_num_threads(std::max(1, threads_total / n_jobs));
    for (std::size_t k; (k = next++) < jobs.size();) {
      Job& j = jobs[k];
      RunOptions ro;
      ro.out_dir = (fs::path(opt.out) / j.problem->name / j.spec.label).string();
      ro.label = j.spec.label;
      ro.variant = j.spec.variant;
      ro.resolution = j.spec.resolution;
      ro.progress = opt.progress;
      ro.defects = opt.defects;
      ro.defect_name = opt.defect;
      ro.sole_run = n_jobs == 1;
      try {
        ParamSet params = problem_params(*j.problem);
        for (const auto& o : j.spec.overrides) params.set_override(o);
        if (opt.reuse && reusable(*j.problem, params, ro.out_dir, j.result)) {
          std::lock_guard<std::mutex> lock(io);
          std::fprintf(stderr, "[%zu/%zu] %s/%s reused (%s/result.json)\n", k + 1, jobs.size(),
                       j.problem->name.c_str(), j.spec.label.c_str(), ro.out_dir.c_str());
          continue;
        }
        j.result = execute_run(*j.problem, params, ro);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(io);
        input_error = j.problem->name + "/" + j.spec.label + ": " + e.what();
        j.result = {{"status", "failed"}, {"error", e.what()}, {"metrics", json::object()},
                    {"problem", j.problem->name}, {"label", j.spec.label}, {"variant", j.spec.variant},
                    {"snapshots", json::array()}};
      }
      std::lock_guard<std::mutex> lock(io);
      // A failed run may carry no metrics: read the wall time defensively.
      const json& m = j.result.contains("metrics") ? j.result["metrics"] : json::object();
      const double wall = m.is_object() && m.contains("wall_seconds") ? m["wall_seconds"].get<double>() : 0.0;
      std::fprintf(stderr, "[%zu/%zu] %s/%s %s (%.2f s)\n", k + 1, jobs.size(), j.problem->name.c_str(),
                   j.spec.label.c_str(), j.result["status"].get<std::string>().c_str(), wall);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < n_jobs; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  int passed = 0, failed = 0;
  DefectTally tally;
  json out_problems = json::array();
  bool all = true;
  for (const Problem* p : problems) {
    std::vector<Job*> mine;
    for (auto& j : jobs)
      if (j.problem == p) mine.push_back(&j);
    if (mine.empty() && !opt.defect.empty()) continue;  // no check of this problem claims the defect
    json pr = evaluate_problem(*p, opt.tier, mine, passed, failed, opt.defect, tally, !opt.run_patterns.empty());
    all = all && pr["pass"].get<bool>();
    out_problems.push_back(pr);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  json report = {{"schema", "aprsph-report/1"},
                 {"meta",
                  {{"commit", build_commit()}, {"compiler", build_compiler()}, {"flags", build_flags()},
                   {"threads", threads_total}, {"jobs", n_jobs}, {"machine", machine_info()},
                   {"tier", tier_name(opt.tier)}, {"started", utc_now()}, {"wall_seconds", wall},
                   {"injected_defect", opt.defect}, {"runs", opt.run_patterns}}},
                 {"pass", all},
                 {"problems", out_problems}};
  const fs::path path = fs::path(opt.out) / "report.json";
  {
    std::ofstream f(path.string() + ".tmp");
    f << report.dump(1) << "\n";
  }
  fs::rename(path.string() + ".tmp", path);
  if (!input_error.empty()) std::fprintf(stderr, "error: %s\n", input_error.c_str());
  const int report_status = opt.report ? run_report(opt.out) : 0;
  if (report_status != 0) ++failed;
  if (!opt.defect.empty()) {
    // Defect mode: the verdict is whether the checks that claim this defect all caught it.
    std::printf("defect %s: %d checks caught it, %d missed it\n", opt.defect.c_str(), tally.caught, tally.missed);
    std::printf("%d passed, %d failed\n", tally.caught, tally.missed);
    return (tally.missed == 0 && tally.caught > 0) ? 0 : 1;
  }
  std::printf("verify %s: %s (%.1f s), report in %s\n", tier_name(opt.tier), all ? "all checks pass" : "FAILURES",
              wall, path.string().c_str());
  std::printf("%d passed, %d failed\n", passed, failed);
  return (all && report_status == 0) ? 0 : 1;
}

}  // namespace aprsph::verification
