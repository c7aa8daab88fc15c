// `aprsph verify --prove-checks`: the tier rerun under every defect its checks claim, and the catch
// margin (value under the defect over the bound) of every claim, written to OUT/catch_margins.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "solver/core/error.hpp"
#include "verification/registry.hpp"
#include "verification/runner/verify.hpp"

namespace aprsph::verification {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The defects claimed by the tier's checks of the selected problems, in order of first claim.
std::vector<std::string> claimed_defects(const VerifyOptions& vo) {
  std::vector<std::string> defects;
  for (const auto& p : all_problems()) {
    if (!vo.only.empty() && std::find(vo.only.begin(), vo.only.end(), p.name) == vo.only.end()) continue;
    // A check on a run kept to fail shows what a missing ingredient costs; its twin on the default
    // run (the same bound) is the one that claims defects.
    std::set<std::string> kept_failing;
    for (const RunSpec& r : p.runs(vo.tier))
      if (r.expect_failure) kept_failing.insert(r.label);
    for (const auto& c : p.checks) {
      if (std::find(c.tiers.begin(), c.tiers.end(), vo.tier) == c.tiers.end()) continue;
      if (kept_failing.count(c.run)) continue;
      if (c.catches.empty()) throw InputError("check " + p.name + "/" + c.name + " claims to catch no defect");
      for (const auto& d : c.catches)
        if (std::find(defects.begin(), defects.end(), d) == defects.end()) defects.push_back(d);
    }
  }
  return defects;
}

// Per problem, the runs the checks claiming `defect` read; a problem-level check (a fitted order)
// needs them all, and then the problem has no entry.
std::map<std::string, std::set<std::string>> runs_for(const VerifyOptions& vo, const std::string& defect) {
  std::map<std::string, std::set<std::string>> out;
  for (const auto& p : all_problems()) {
    std::set<std::string> labels;
    bool all = false, any = false;
    for (const auto& c : p.checks) {
      if (std::find(c.tiers.begin(), c.tiers.end(), vo.tier) == c.tiers.end()) continue;
      if (std::find(c.catches.begin(), c.catches.end(), defect) == c.catches.end()) continue;
      any = true;
      if (c.run.empty()) all = true;
      else labels.insert(c.run);
    }
    if (!all) out[p.name] = any ? labels : std::set<std::string>{};
  }
  return out;
}

// The claims of one defect run, read back from its report.json.
void collect_margins(const fs::path& report_path, const std::string& defect, json& out) {
  std::ifstream in(report_path);
  if (!in) return;
  const json report = json::parse(in);
  for (const auto& p : report["problems"])
    for (const auto& c : p["checks"]) {
      if (!c.contains("catch_margin")) continue;
      out.push_back({{"problem", p["name"]}, {"check", c["name"]}, {"metric", c["metric"]}, {"run", c["run"]},
                     {"kind", c["kind"]}, {"defect", defect}, {"value", c["value"]}, {"threshold", c["threshold"]},
                     {"baseline", c["baseline"]}, {"margin", c["catch_margin"]}, {"caught", !c["pass"].get<bool>()}});
    }
}

double margin_value(const json& m) { return m.is_string() ? INFINITY : m.get<double>(); }

void write_margins(const VerifyOptions& vo, const json& margins) {
  const fs::path path = fs::path(vo.out) / "catch_margins.json";
  fs::create_directories(vo.out);
  {
    std::ofstream f(path.string() + ".tmp");
    f << json{{"schema", "aprsph-margins/1"}, {"tier", tier_name(vo.tier)}, {"clear_margin", kClearMargin},
              {"margins", margins}}
             .dump(1)
      << "\n";
  }
  fs::rename(path.string() + ".tmp", path);
}

}  // namespace

int prove_checks(VerifyOptions vo) {
  const std::vector<std::string> defects = claimed_defects(vo);
  int bad = 0;
  const std::string base = vo.out;
  json margins = json::array();
  for (const auto& d : defects) {
    VerifyOptions v = vo;
    v.defects = InjectedDefects{};
    if (!v.defects.set(d)) throw InputError("a check claims the unknown defect '" + d + "'");
    v.defect = d;
    v.report = false;
    v.out = base + "/defect_" + d;
    v.only_runs = runs_for(vo, d);
    if (run_verify(v) != 0) ++bad;
    collect_margins(fs::path(v.out) / "report.json", d, margins);
  }
  write_margins(vo, margins);
  int weak = 0;
  for (const auto& m : margins) {
    const double x = margin_value(m["margin"]);
    if (x >= kClearMargin) continue;
    ++weak;
    std::printf("%-6s %-16s %-34s %-24s margin %.3g\n", x > 1.0 ? "WEAK" : "MISSED",
                m["problem"].get<std::string>().c_str(), m["check"].get<std::string>().c_str(),
                m["defect"].get<std::string>().c_str(), x);
  }
  std::printf("prove-checks: %zu defects, %d not caught by every check that claims them; %zu claims, %d with a "
              "catch margin below %.1f; margins in %s/catch_margins.json\n",
              defects.size(), bad, margins.size(), weak, kClearMargin, base.c_str());
  return (bad == 0 && !defects.empty()) ? 0 : 1;
}

}  // namespace aprsph::verification
