// The `aprsph` command: list, run, verify and bench subcommands (git style), each with --help.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "solver/core/error.hpp"
#include "solver/io/snapshot.hpp"
#include "verification/registry.hpp"
#include "verification/runner/bench.hpp"
#include "verification/runner/run_loop.hpp"
#include "verification/runner/verify.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

int cmd_run(const std::string& name, const std::string& config, const std::vector<std::string>& sets,
            const std::string& out, const std::string& restart) {
  const Problem& problem = find_problem(name);
  ParamSet params = problem_params(problem);
  if (!restart.empty()) {
    // Parameters come from the snapshot; --set may still change e.g. t_end.
    SnapshotMeta meta;
    const int d = snapshot_dimension(restart);
    if (d == 1) { Simulation<1> s; meta = read_snapshot(restart, s); }
    else if (d == 2) { Simulation<2> s; meta = read_snapshot(restart, s); }
    else { Simulation<3> s; meta = read_snapshot(restart, s); }
    if (!meta.problem.empty() && meta.problem != name)
      throw InputError("snapshot " + restart + " belongs to problem '" + meta.problem + "', not '" + name + "'");
    for (const auto& [k, v] : meta.parameters) params.set_text(k, v, restart);
  }
  if (!config.empty()) params.load_toml_file(config);
  for (const auto& s : sets) params.set_override(s);
  RunOptions opt;
  opt.out_dir = out;
  opt.label = name;
  opt.restart_from = restart;
  const auto result = execute_run(problem, params, opt);
  if (result["status"] != "ok") {
    std::fprintf(stderr, "error: %s\n", result["error"].get<std::string>().c_str());
    return 2;
  }
  std::printf("%s: %zu particles, %g steps, %.3f s\n", name.c_str(), result["n_particles"].get<std::size_t>(),
              result["metrics"]["steps"].get<double>(), result["metrics"]["wall_seconds"].get<double>());
  for (const auto& [k, v] : result["metrics"].items()) std::printf("  %-28s %.6g\n", k.c_str(), v.get<double>());
  std::printf("wrote %s/result.json\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aprsph: compressible SPH with two-way adaptive particle refinement, and its verification harness"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("--threads", threads, "OpenMP threads (default: all cores)");

  auto* list = app.add_subcommand("list", "list the problems, one line each");

  auto* run = app.add_subcommand("run", "run one problem");
  std::string problem, config, out, restart;
  std::vector<std::string> sets;
  run->add_option("problem", problem, "problem name (see `aprsph list`)")->required();
  run->add_option("--config", config, "TOML parameter file");
  run->add_option("--set", sets, "override a parameter: key=value (repeatable)");
  run->add_option("--out", out, "output directory")->required();
  run->add_option("--restart", restart, "continue from this snapshot (parameters come from it)");
  run->add_option("--threads", threads, "OpenMP threads");

  auto* verify = app.add_subcommand("verify", "run the verification catalogue for a tier and gate on its checks");
  std::string tier = "smoke", only, vout = "verify-out";
  int jobs = 1;
  bool no_report = false, progress = false;
  verify->add_option("--tier", tier, "smoke, standard or full");
  verify->add_option("--only", only, "comma-separated problem names");
  verify->add_option("--out", vout, "output directory");
  verify->add_option("--jobs", jobs, "runs in parallel (threads are shared between them)");
  verify->add_flag("--no-report", no_report, "skip the Python report");
  verify->add_flag("--progress", progress, "progress lines for each run");
  verify->add_option("--threads", threads, "OpenMP threads");
  std::string defect;
  bool prove = false, with_margins = false;
  verify->add_flag("--margins", with_margins,
                   "also rerun the tier under every claimed defect (OUT/defects) so the report lists each check's "
                   "catch margin");
  verify->add_flag("--prove-checks", prove,
                   "TEST ONLY: rerun the tier once per defect that its checks claim to catch; exit 0 only if each is caught");
  verify->add_option("--inject-defect", defect, "TEST ONLY: inject a solver defect; exit 0 only if every check that claims to catch it fails");

  BenchOptions bench_opt;
  auto* bench = app.add_subcommand("bench", "throughput benchmark: density, force and whole step on 3D lattices, and 3D Sod");
  bench->add_option("--n", bench_opt.sizes, "particle counts (rounded to a cube), comma-separated")->delimiter(',');
  bench->add_option("--kernel", bench_opt.kernel, "kernel");
  bench->add_option("--h-fact", bench_opt.h_fact, "h_fact");
  bench->add_option("--steps", bench_opt.steps, "steps per measurement");
  bench->add_option("--json", bench_opt.json_path, "write the results as JSON");
  bench->add_flag("--no-sod", bench_opt.skip_sod, "skip the 3D Sod measurement");
  bench->add_option("--threads", threads, "OpenMP threads");

  CLI11_PARSE(app, argc, argv);
  if (threads > 0) omp_set_num_threads(threads);
  try {
    if (*list) {
      for (const auto& p : all_problems()) std::printf("%-18s %s\n", p.name.c_str(), p.summary.c_str());
      return 0;
    }
    if (*run) return cmd_run(problem, config, sets, out, restart);
    if (*verify) {
      VerifyOptions vo;
      vo.tier = parse_tier(tier);
      vo.only = split_list(only);
      vo.out = vout;
      vo.jobs = jobs;
      vo.report = !no_report;
      vo.progress = progress;
      if (!defect.empty() && !vo.defects.set(defect)) {
        std::string known;
        for (const auto& n : InjectedDefects::names()) known += (known.empty() ? "" : ", ") + n;
        throw InputError("unknown --inject-defect '" + defect + "' (expected one of " + known + ")");
      }
      vo.defect = defect;
      if (!defect.empty()) vo.report = false;
      if (prove) return prove_checks(vo);
      if (!with_margins) return run_verify(vo);
      // The clean tier, then the defect runs beside it; the report reads OUT/defects/catch_margins.json.
      VerifyOptions clean = vo, proof = vo;
      clean.report = false;
      proof.report = false;
      proof.out = vo.out + "/defects";
      const int status = run_verify(clean);
      const int proven = prove_checks(proof);
      const int report = vo.report ? run_report(vo.out) : 0;
      return status != 0 || proven != 0 || report != 0 ? 1 : 0;
    }
    if (*bench) return run_bench(bench_opt);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
  return 0;
}
