// The `aprsph` command: list, params, run, render, verify, compare and bench subcommands (git style), each with --help.
// Built again with APRSPH_MPI_MAIN as `aprsph-mpi` (with MPI): the same command, whose `run`, started
// by mpiexec, decomposes the run over the processes (MpiDomain); rank 0 alone prints and writes.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "solver/core/error.hpp"
#include "solver/core/files.hpp"
#include "solver/io/snapshot.hpp"
#include "verification/registry.hpp"
#include "verification/runner/bench.hpp"
#include "verification/runner/compare.hpp"
#include "verification/runner/describe.hpp"
#include "verification/runner/interrupt.hpp"
#include "verification/runner/python.hpp"
#include "verification/runner/resume.hpp"
#include "verification/runner/run_loop.hpp"
#include "verification/runner/size_check.hpp"
#include "verification/runner/verify.hpp"

#ifdef APRSPH_MPI_MAIN
#include <mpi.h>

#include "solver/mpi/mpi_domain.hpp"
#endif

using namespace aprsph;
using namespace aprsph::verification;
namespace fs = std::filesystem;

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

// The processes a run is decomposed over: those mpiexec started (aprsph-mpi), or none.
Decomposition process_decomposition() {
  Decomposition d;
#ifdef APRSPH_MPI_MAIN
  MPI_Comm_rank(MPI_COMM_WORLD, &d.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &d.size);
  // TEST ONLY: APRSPH_TEST_STALE_GHOSTS=1 leaves ghosts stale through the density pass
  // (MpiDomain::defect_stale_ghosts), the defect ci/check_mpi_run.py must see.
  const char* stale = std::getenv("APRSPH_TEST_STALE_GHOSTS");
  const bool defect = stale && std::string(stale) == "1";
  const auto make = [defect](auto domain) {
    domain->defect_stale_ghosts = defect;
    return domain;
  };
  d.d1 = [make] { return make(std::make_shared<MpiDomain<1>>(MPI_COMM_WORLD)); };
  d.d2 = [make] { return make(std::make_shared<MpiDomain<2>>(MPI_COMM_WORLD)); };
  d.d3 = [make] { return make(std::make_shared<MpiDomain<3>>(MPI_COMM_WORLD)); };
#endif
  return d;
}

struct RunArgs {
  std::string problem, config, out, restart, resume, max_memory;
  std::vector<std::string> sets;
  bool dry = false;
};

// The problem's parameters after --config, --set and the defaults that follow from them.
ParamSet configured_params(const Problem& problem, const RunArgs& a) {
  ParamSet params = problem_params(problem);
  if (!a.config.empty()) params.load_toml_file(a.config);
  for (const auto& s : a.sets) params.set_override(s);
  resolve_run_defaults(problem, params);
  return params;
}

std::string dims_text(const Problem& p) {
  std::string t;
  for (int d : p.dims) t += (t.empty() ? "" : ", ") + std::to_string(d);
  return t;
}

int cmd_params(const RunArgs& a) {
  const Problem& problem = find_problem(a.problem);
  const ParamSet params = configured_params(problem, a);
  std::printf("%s, dim %ld (dimensions %s): %s\n", problem.name.c_str(), params.integer("dim"), dims_text(problem).c_str(),
              problem.summary.c_str());
  std::fputs(params_table(params).c_str(), stdout);
  return 0;
}

int cmd_dry_run(const RunArgs& a) {
  if (!a.restart.empty() || !a.resume.empty())
    throw InputError("--dry-run sets up a fresh run: it cannot be combined with --restart or --resume");
  const Problem& problem = find_problem(a.problem);
  RunOptions opt;
  if (!a.max_memory.empty()) opt.max_memory = parse_memory_size(a.max_memory);
  const DryRun d = dry_run(problem, configured_params(problem, a), opt);
  std::fputs(dry_run_text(problem.name, d).c_str(), stdout);
  return 0;
}

// The parameters a snapshot was written with, checked to belong to `name`.
void parameters_from_snapshot(const std::string& path, const std::string& name, ParamSet& params) {
  const SnapshotMeta meta = read_snapshot_guarded(path);
  if (!meta.problem.empty() && meta.problem != name)
    throw InputError("snapshot " + path + " belongs to problem '" + meta.problem + "', not '" + name + "'");
  for (const auto& [k, v] : meta.parameters) params.set_text(k, v, path);
  // A missing one would silently take its default: not the run the snapshot belongs to.
  for (const auto& [k, spec] : params.specs())
    if (!meta.parameters.count(k))
      throw InputError("snapshot " + path + " does not record parameter '" + k + "' (written by another aprsph?)");
}

int cmd_run(RunArgs a) {
  if (a.dry) return cmd_dry_run(a);
  const Problem& problem = find_problem(a.problem);
  ParamSet params = problem_params(problem);
  RunOptions opt;
  if (!a.resume.empty()) {
    if (!a.config.empty() || !a.sets.empty())
      throw InputError("--resume continues a run as it was configured: --config and --set cannot change it");
    if (!a.out.empty() && fs::path(a.out).lexically_normal() != fs::path(a.resume).lexically_normal())
      throw InputError("--resume DIR writes into DIR itself: drop --out " + a.out);
    const ResumePoint at = find_resume_snapshot(a.resume);
    if (!at.skipped.empty()) std::fprintf(stderr, "note: passed over %s\n", at.skipped.c_str());
    a.restart = at.snapshot;
    a.out = a.resume;
    opt.resume = true;
  }
  if (a.out.empty()) throw InputError("run needs --out DIR (or --resume DIR)");
  // Parameters come from the snapshot; --set may still change e.g. t_end.
  if (!a.restart.empty()) parameters_from_snapshot(a.restart, a.problem, params);
  if (!a.config.empty()) params.load_toml_file(a.config);
  for (const auto& s : a.sets) params.set_override(s);
  opt.out_dir = a.out;
  opt.label = a.problem;
  opt.restart_from = a.restart;
  if (!a.max_memory.empty()) opt.max_memory = parse_memory_size(a.max_memory);
  opt.decomposition = process_decomposition();
  install_interrupt_handlers();
  const auto result = execute_run(problem, params, opt);
  if (opt.decomposition.rank != 0) return result["status"] == "ok" ? 0 : 2;
  if (result["status"] == "interrupted") {
    std::fprintf(stderr, "stopped: %s (continue with: aprsph run %s --resume %s)\n",
                 result["error"].get<std::string>().c_str(), a.problem.c_str(), a.out.c_str());
    return 128 + result["signal"].get<int>();
  }
  if (result["status"] != "ok") {
    std::fprintf(stderr, "error: %s\n", result["error"].get<std::string>().c_str());
    return 2;
  }
  std::printf("%s: %zu particles, %g steps, %.3f s\n", a.problem.c_str(), result["n_particles"].get<std::size_t>(),
              result["metrics"]["steps"].get<double>(), result["metrics"]["wall_seconds"].get<double>());
  for (const auto& [k, v] : result["metrics"].items()) std::printf("  %-28s %.6g\n", k.c_str(), v.get<double>());
  std::printf("wrote %s/result.json\n", a.out.c_str());
  return 0;
}

// An exception ended the command: in aprsph-mpi, perhaps on this process alone.
bool g_error_thrown = false;

// Prints an error (in aprsph-mpi, on rank 0 alone: every process meets bad input alike) and
// returns the exit status.
int fail(const char* what, int status) {
  g_error_thrown = true;
#ifdef APRSPH_MPI_MAIN
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return status;
#endif
  std::fprintf(stderr, "error: %s\n", what);
  return status;
}

// CLI11 check: a readable regular file (a directory or a missing path is refused).
CLI::Validator readable_file(const std::string& what) {
  return CLI::Validator(
      [what](std::string& path) {
        try {
          require_readable_file(path, what);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      "FILE");
}

// CLI11 check: one of the registered problems.
CLI::Validator problem_name() {
  return CLI::Validator(
      [](std::string& name) {
        try {
          find_problem(name);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      "PROBLEM");
}

}  // namespace

// The command's body; main() below wraps it (in aprsph-mpi, between MPI_Init and MPI_Finalize).
int command(int argc, char** argv) {
  CLI::App app{"aprsph: compressible SPH with two-way adaptive particle refinement, and its verification harness"};
  // One line per error (before the subcommands, which copy it).
  app.failure_message([](const CLI::App*, const CLI::Error& e) { return "error: " + std::string(e.what()) + " (see --help)\n"; });
  app.require_subcommand(1);
  int threads = 0;
  const auto thread_range = CLI::Range(1, 1024);
  app.add_option("--threads", threads, "OpenMP threads (default: all cores)")->check(thread_range);

  auto* list = app.add_subcommand("list", "list the problems, one line each");

  RunArgs pa;
  auto* params_cmd = app.add_subcommand(
      "params", "a problem's parameters: value after the dimension and --set, type, allowed range, meaning");
  params_cmd->add_option("problem", pa.problem, "problem name (see `aprsph list`)")->required()->check(problem_name());
  params_cmd->add_option("--config", pa.config, "TOML parameter file")->check(readable_file("parameter file"));
  params_cmd->add_option("--set", pa.sets, "override a parameter: key=value (repeatable), e.g. dim=3");

  auto* run = app.add_subcommand("run", "run one problem");
  RunArgs ra;
  run->add_option("problem", ra.problem, "problem name (see `aprsph list`)")->required()->check(problem_name());
  run->add_option("--config", ra.config, "TOML parameter file")->check(readable_file("parameter file"));
  run->add_option("--set", ra.sets, "override a parameter: key=value (repeatable)");
  run->add_option("--out", ra.out, "output directory (required unless --resume)");
  auto* restart_opt = run->add_option("--restart", ra.restart, "continue from this snapshot (parameters come from it)")
                          ->check(readable_file("snapshot"));
  run->add_option("--resume", ra.resume,
                  "continue the killed or interrupted run in DIR from its newest complete snapshot, appending to its logs")
      ->excludes(restart_opt);
  run->add_option("--max-memory", ra.max_memory,
                  "refuse a run estimated to need more (e.g. 8G, 512M; none: no limit; default: available memory)");
  run->add_option("--threads", threads, "OpenMP threads")->check(thread_range);
  run->add_flag("--dry-run", ra.dry,
                "set up, print the particle count, memory estimate and expected steps, and exit (writes nothing)");

  auto* verify = app.add_subcommand("verify", "run the verification catalogue for a tier and gate on its checks");
  std::string tier = "smoke", only, vout = "verify-out";
  int jobs = 1;
  bool no_report = false, progress = false;
  verify->add_option("--tier", tier, "smoke, standard or full")->check(CLI::IsMember({"smoke", "standard", "full"}));
  verify->add_option("--only", only, "comma-separated problem names");
  std::string run_patterns;
  bool reuse = false;
  verify->add_flag("--reuse", reuse,
                   "read back each run that already finished in OUT with this build and the same parameters "
                   "instead of running it again");
  verify->add_option("--runs", run_patterns,
                     "comma-separated shell patterns of run labels (d2_*,d3_apr): only those runs; checks of the "
                     "others are skipped");
  verify->add_option("--out", vout, "output directory");
  verify->add_option("--jobs", jobs, "runs in parallel (threads are shared between them)")->check(CLI::Range(1, 256));
  verify->add_flag("--no-report", no_report, "skip the Python report");
  verify->add_flag("--progress", progress, "progress lines for each run");
  verify->add_option("--threads", threads, "OpenMP threads")->check(thread_range);
  std::string defect;
  bool prove = false, with_margins = false;
  verify->add_flag("--margins", with_margins,
                   "also rerun the tier under every claimed defect (OUT/defects) so the report lists each check's "
                   "catch margin");
  verify->add_flag("--prove-checks", prove,
                   "TEST ONLY: rerun the tier once per defect that its checks claim to catch; exit 0 only if each is caught");
  verify->add_option("--inject-defect", defect, "TEST ONLY: inject a solver defect; exit 0 only if every check that claims to catch it fails");

  std::string render_snapshot, render_out, render_field = "density";
  bool render_column = false, render_slice = false;
  double render_z = NAN;
  auto* render = app.add_subcommand(
      "render", "a PNG of a snapshot by SPH interpolation: 1D profile, 2D map, 3D slice or column; APR levels beside");
  render->add_option("snapshot", render_snapshot, "snap_NNNN.h5")->required()->check(readable_file("snapshot"));
  render->add_option("--out", render_out, "PNG to write")->required();
  render->add_option("--field", render_field, "density, velocity or level")
      ->check(CLI::IsMember({"density", "velocity", "level"}));
  auto* slice_flag = render->add_flag("--slice", render_slice, "3D: the slice through z (default)");
  render->add_flag("--column", render_column, "3D: the column through z")->excludes(slice_flag);
  render->add_option("--z", render_z, "3D slice: its z (default the box's middle)");

  CompareOptions compare_opt;
  auto* compare = app.add_subcommand(
      "compare", "two runs (result.json or run dirs): metrics side by side with B/A; two report.json: checks that moved");
  compare->add_option("a", compare_opt.a, "result.json, report.json or the directory holding it")->required();
  compare->add_option("b", compare_opt.b, "the same kind as A")->required();
  compare->add_flag("--all", compare_opt.all, "reports: list the checks that did not move too");
  compare->add_option("--rel-tol", compare_opt.rel_tol, "reports: relative change below which a value has not moved")
      ->check(CLI::Range(0.0, 1.0));

  BenchOptions bench_opt;
  auto* bench = app.add_subcommand("bench", "throughput benchmark: density, force and whole step on 3D lattices, and 3D Sod");
  bench->add_option("--n", bench_opt.sizes, "particle counts (rounded to a cube), comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(8.0, 2e9));
  bench->add_option("--kernel", bench_opt.kernel, "kernel")
      ->check(CLI::IsMember({"cubic", "quintic", "wendland2", "wendland4", "wendland6"}));
  bench->add_option("--h-fact", bench_opt.h_fact, "h_fact")->check(CLI::Range(0.5, 3.0));
  bench->add_option("--steps", bench_opt.steps, "steps per measurement")->check(CLI::Range(1, 1000000));
  bench->add_option("--json", bench_opt.json_path, "write the results as JSON");
  bench->add_flag("--no-sod", bench_opt.skip_sod, "skip the 3D Sod measurement");
  bench->add_flag("--phantom-table", bench_opt.phantom_table,
                  "also run 3D Sod in Phantom's setup (82 944 particles, t = 0.2) with quintic and Wendland C2, "
                  "beside Phantom's quoted figures (a few minutes)");
  bench->add_option("--threads", threads, "OpenMP threads")->check(thread_range);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and bad options: printed once (in aprsph-mpi, by rank 0 alone).
    if (process_decomposition().rank != 0) return e.get_exit_code();
    return app.exit(e);
  }
  if (threads > 0) omp_set_num_threads(threads);
#ifdef APRSPH_MPI_MAIN
  if (!*run && !*list && !*params_cmd) {
    std::fprintf(stderr, "error: aprsph-mpi runs `run` (under mpiexec); use aprsph for the other subcommands\n");
    return 2;
  }
#endif
  try {
    if (*list) {
      for (const auto& p : all_problems()) std::printf("%-18s %s\n", p.name.c_str(), p.summary.c_str());
      return 0;
    }
    if (*params_cmd) return cmd_params(pa);
    if (*run) return cmd_run(ra);
    if (*verify) {
      VerifyOptions vo;
      vo.tier = parse_tier(tier);
      vo.only = split_list(only);
      for (const auto& name : vo.only) find_problem(name);
      vo.run_patterns = split_list(run_patterns);
      vo.reuse = reuse;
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
      if (reuse && (prove || with_margins || !defect.empty()))
        throw InputError("--reuse reads back clean runs: it does not combine with --inject-defect, --prove-checks or --margins");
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
    if (*compare) return run_compare(compare_opt);
    if (*render) {
      std::vector<std::string> args{render_snapshot, "--out", render_out, "--field", render_field,
                                    render_column ? "--column" : "--slice"};
      if (std::isfinite(render_z)) {
        char z[32];
        std::snprintf(z, sizeof z, "%.17g", render_z);
        args.insert(args.end(), {"--z", z});
      }
      const int status = run_python_module("aprsph_report.render", args);
      if (status < 0) throw InputError("render needs the report package (verification/report), which is not installed");
      return status;
    }
    if (*bench) return run_bench(bench_opt);
  } catch (const InputError& e) {
    return fail(e.what(), 2);
  } catch (const std::exception& e) {
    return fail(e.what(), 3);
  }
  return 0;
}

#ifdef APRSPH_MPI_MAIN
// Every process runs the command; rank 0 alone prints. A run that ends (ok, failed, interrupted)
// ends on every process together; an error thrown ends every process through MPI_Abort, since
// another process may be waiting in a collective call (bad input is met by every process alike,
// and rank 0 names it).
int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank != 0 && !std::freopen("/dev/null", "w", stdout)) return 3;
  const int status = command(argc, argv);
  if (g_error_thrown && size > 1) {
    std::fflush(nullptr);
    MPI_Abort(MPI_COMM_WORLD, status);
  }
  MPI_Finalize();
  return status;
}
#else
int main(int argc, char** argv) { return command(argc, argv); }
#endif
