# Verification layer: registry, metrics, runner (the `aprsph` command) and reports. The problems in
# ../problems/ are discovered here: every problems/*.cpp defines APRSPH_PROBLEM(<file stem>), and a
# generated index calls each factory, so no static registration can be dropped by the linker.
add_library(aprsph_verification STATIC
  registry.cpp
  runner/common_params.cpp
  runner/compare.cpp
  runner/describe.cpp
  runner/interrupt.cpp
  runner/invariants.cpp
  runner/isolated.cpp
  runner/param_units.cpp
  runner/prove_checks.cpp
  runner/python.cpp
  runner/resume.cpp
  runner/run_loop.cpp
  runner/run_state.cpp
  runner/size_check.cpp
  runner/verify.cpp
  runner/bench.cpp)
target_include_directories(aprsph_verification PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(aprsph_verification
  PUBLIC aprsph_solver aprsph_reference nlohmann_json::nlohmann_json PkgConfig::FFTW3)

execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE APRSPH_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT APRSPH_GIT_COMMIT)
  set(APRSPH_GIT_COMMIT unknown)
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(APRSPH_FLAGS_TEXT "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
# The architecture the build targets (the top-level aprsph_options), so reports and benchmarks say it.
if(APRSPH_NATIVE)
  string(APPEND APRSPH_FLAGS_TEXT " -march=native")
endif()
target_compile_definitions(aprsph_verification PRIVATE
  APRSPH_COMMIT="${APRSPH_GIT_COMMIT}"
  APRSPH_CXX_FLAGS="${APRSPH_FLAGS_TEXT}"
  APRSPH_PYTHON="${APRSPH_PYTHON}"
  APRSPH_REPORT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/report")

# Problem discovery.
file(GLOB problem_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/problems/*.cpp)
list(SORT problem_sources)
set(problem_stems "")
set(index_decls "")
set(index_calls "")
set(index_stems "")
foreach(src ${problem_sources})
  get_filename_component(stem ${src} NAME_WE)
  list(APPEND problem_stems ${stem})
  string(APPEND index_decls "::aprsph::verification::Problem aprsph_make_problem_${stem}();\n")
  string(APPEND index_calls "  v.push_back(aprsph_make_problem_${stem}());\n")
  string(APPEND index_stems "\"${stem}\", ")
endforeach()
set(APRSPH_PROBLEM_STEMS ${problem_stems} CACHE INTERNAL "problem file stems")
configure_file(problem_index.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/problem_index.cpp @ONLY)
add_library(aprsph_problems OBJECT ${problem_sources} ${CMAKE_CURRENT_BINARY_DIR}/problem_index.cpp)
target_link_libraries(aprsph_problems PUBLIC aprsph_verification)

add_executable(aprsph runner/main.cpp)
target_link_libraries(aprsph PRIVATE aprsph_problems aprsph_verification CLI11::CLI11)
set_target_properties(aprsph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# aprsph-mpi: the same command with MPI, whose `run` under mpiexec decomposes the run (main.cpp).
if(APRSPH_WITH_MPI)
  add_executable(aprsph-mpi runner/main.cpp)
  target_compile_definitions(aprsph-mpi PRIVATE APRSPH_MPI_MAIN)
  target_link_libraries(aprsph-mpi PRIVATE aprsph_problems aprsph_verification CLI11::CLI11 MPI::MPI_CXX)
  set_target_properties(aprsph-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

if(APRSPH_BUILD_TESTS)
  file(GLOB verification_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(aprsph_verification_tests ${verification_test_sources})
  target_link_libraries(aprsph_verification_tests PRIVATE aprsph_problems aprsph_verification GTest::gtest_main)
  target_compile_definitions(aprsph_verification_tests PRIVATE
    APRSPH_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
  aprsph_discover_tests(aprsph_verification_tests unit verification)

  # mpi.np<P>: a run decomposed over P processes against the same run in one (verification/mpi),
  # with one OpenMP thread per process; 4 processes oversubscribe a 2-core machine.
  if(APRSPH_WITH_MPI)
    add_executable(aprsph_mpi_tests mpi/mpi_agreement_test.cpp)
    target_link_libraries(aprsph_mpi_tests PRIVATE aprsph_problems aprsph_verification MPI::MPI_CXX GTest::gtest)
    foreach(np 1 2 4)
      add_test(NAME mpi.np${np}
        COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe ${MPIEXEC_PREFLAGS}
                $<TARGET_FILE:aprsph_mpi_tests> ${MPIEXEC_POSTFLAGS})
      set_tests_properties(mpi.np${np} PROPERTIES LABELS "mpi" PROCESSORS 2 ENVIRONMENT
        "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
    endforeach()
    # mpi.run: `aprsph-mpi run` under mpiexec on 2 and 4 processes writes the run `aprsph run`
    # writes (snapshots, conservation rows, metrics), and restarts across process counts;
    # mpi.run.defect: the same comparison sees ghosts left stale (ci/check_mpi_run.py).
    add_test(NAME mpi.run
      COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_mpi_run.py $<TARGET_FILE:aprsph> $<TARGET_FILE:aprsph-mpi>
              ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/mpi_run)
    add_test(NAME mpi.run.defect
      COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_mpi_run.py $<TARGET_FILE:aprsph> $<TARGET_FILE:aprsph-mpi>
              ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/mpi_run_defect --defect)
    set_tests_properties(mpi.run mpi.run.defect PROPERTIES LABELS "mpi" PROCESSORS 2)
  endif()

  # verify.<problem>.<tier>: the catalogue as ctest tests, labelled by tier (ctest -L smoke is the CI gate);
  # each also runs the Python report, whose recheck of the metrics from the snapshots must agree.
  # The smoke tier's runs and the defect proofs take one thread each, and ctest -j spreads the tests over
  # the cores: their runs are small (1D, or a few thousand particles), where a second thread gains nothing
  # and, with two tests on two cores, spinning OpenMP threads made them 3 to 6 times slower (measured:
  # apr_deep's d1_mach2 15 s alone on one thread, 15 s on two, 53 s under ctest -j2 on two each). The
  # results do not depend on it: every run gives the same bits with any thread count.
  foreach(stem ${problem_stems})
    foreach(tier smoke standard full)
      set(threads)
      if(tier STREQUAL "smoke")
        set(threads --threads 1)
      endif()
      add_test(NAME verify.${stem}.${tier}
        COMMAND $<TARGET_FILE:aprsph> verify --tier ${tier} --only ${stem} ${threads}
                --out ${PROJECT_BINARY_DIR}/verify/${tier}/${stem})
      set_tests_properties(verify.${stem}.${tier} PROPERTIES LABELS "verify;${tier}")
    endforeach()
  endforeach()

  # defect.<problem>: every smoke check is shown to fail on a deliberately broken solver.
  foreach(stem ${problem_stems})
    add_test(NAME defect.${stem}
      COMMAND $<TARGET_FILE:aprsph> verify --tier smoke --only ${stem} --prove-checks --threads 1
              --out ${PROJECT_BINARY_DIR}/verify/defects/${stem})
    set_tests_properties(defect.${stem} PROPERTIES LABELS "verify;defect;smoke")
  endforeach()

  # Bad input: a clear one-line error naming the problem and a non-zero exit (ci/expect_error).
  set(expect ${PROJECT_SOURCE_DIR}/ci/expect_error)
  set(cli_out ${PROJECT_BINARY_DIR}/cli-tests)
  file(WRITE ${cli_out}/bad.toml "gamma = = 1.4\n")
  file(WRITE ${cli_out}/foreign.h5 "this is not an HDF5 file\n")
  # compare's fixtures: two runs of one problem (a parameter and two metrics differ) and two
  # reports (one check changes verdict, one moves in value, one only in B).
  file(WRITE ${cli_out}/result_a.json [=[{"schema": "aprsph-result/1", "problem": "sod_shock", "label": "a", "status": "ok",
    "parameters": {"nx": "64", "kernel": "quintic"}, "metrics": {"rho_l1": 0.004, "steps": 100, "wall_seconds": 2.0}}]=])
  file(WRITE ${cli_out}/result_b.json [=[{"schema": "aprsph-result/1", "problem": "sod_shock", "label": "b", "status": "ok",
    "parameters": {"nx": "128", "kernel": "quintic"}, "metrics": {"rho_l1": 0.002, "steps": 200, "wall_seconds": 2.0}}]=])
  file(WRITE ${cli_out}/report_a.json [=[{"schema": "aprsph-report/1", "meta": {"tier": "smoke", "commit": "aaa"}, "pass": true,
    "problems": [{"name": "sod_shock", "checks": [{"name": "rho_l1", "value": 0.004, "pass": true},
    {"name": "energy", "value": 1e-6, "pass": true}, {"name": "steady", "value": 0.5, "pass": true}]}]}]=])
  file(WRITE ${cli_out}/report_b.json [=[{"schema": "aprsph-report/1", "meta": {"tier": "smoke", "commit": "bbb"}, "pass": false,
    "problems": [{"name": "sod_shock", "checks": [{"name": "rho_l1", "value": 0.04, "pass": false},
    {"name": "energy", "value": 2e-6, "pass": true}, {"name": "steady", "value": 0.5, "pass": true},
    {"name": "new_check", "value": 1, "pass": true}]}]}]=])
  set(cli_cases
    "unknown_problem|unknown problem 'nope'|run,nope"
    "unknown_key|unknown parameter 'foo'|run,sod_shock,--set,foo=1"
    "wrong_type|parameter 'nx' expects an integer|run,sod_shock,--set,nx=abc"
    "gamma_le_1|parameter 'gamma' must be > 1|run,sod_shock,--set,gamma=1"
    "negative_t_end|parameter 't_end' must be >= 0|run,sod_shock,--set,t_end=-1"
    "zero_h_fact|parameter 'h_fact' must be > 0|run,sod_shock,--set,h_fact=0"
    "nan_value|parameter 'rho_l' must be finite|run,sod_shock,--set,rho_l=nan"
    "malformed_set|malformed --set|run,sod_shock,--set,gamma"
    "bad_toml|cannot parse .*bad.toml|run,sod_shock,--config,${cli_out}/bad.toml"
    "foreign_restart|not an HDF5 file|run,sod_shock,--restart,${cli_out}/foreign.h5"
    "missing_restart|does not exist|run,sod_shock,--restart,${cli_out}/missing.h5"
    "bad_dim|parameter 'dim' must be in|run,sod_shock,--set,dim=4"
    "threads_negative|--threads: Value -3 not in range 1 to 1024|run,sod_shock,--threads,-3"
    "threads_zero|--threads: Value 0 not in range|--threads,0,run,sod_shock"
    "config_directory|parameter file '.*' is a directory, not a file|run,sod_shock,--config,${cli_out}"
    "config_missing|parameter file '.*none.toml' does not exist|run,sod_shock,--config,${cli_out}/none.toml"
    "config_not_regular|parameter file '/dev/null' is not a regular file|run,sod_shock,--config,/dev/null"
    "restart_directory|snapshot '.*' is a directory, not a file|run,sod_shock,--restart,${cli_out}"
    "too_many_particles|the run needs about 3.96e.13 particles, more than the 2147483647 the solver can index|run,sod_shock,--set,dim=3,--set,nx=100000"
    "over_memory|the run needs about .* particles and .* MiB, more than the 1.0 MiB allowed by --max-memory|run,sod_shock,--set,dim=3,--set,nx=64,--max-memory,1M"
    "bad_memory_size|--max-memory '8X' is not a size|run,sod_shock,--max-memory,8X"
    "integer_overflow|parameter 'nx' expects a value inside the range of an integer|run,sod_shock,--set,nx=99999999999999999999"
    "nx_above_range|parameter 'nx' must be in \\[8, 1048576\\]|run,sod_shock,--set,nx=100000000"
    "jobs_negative|--jobs: Value -2 not in range 1 to 256|verify,--jobs,-2,--only,sod_shock"
    "unknown_only|unknown problem 'nope'|verify,--only,nope"
    "bad_tier|--tier: .*medium|verify,--tier,medium"
    "runs_no_match|--runs matches no run of the smoke tier|verify,--only,sod_shock,--runs,zzz*"
    "reuse_with_defect|--reuse reads back clean runs: it does not combine with --inject-defect|verify,--only,sound_wave,--reuse,--inject-defect,break_symmetry"
    # Without --out (a fourth field): bench takes none, and --resume writes into DIR itself.
    "bench_bad_n|--n: Value -5 not in range|bench,--n,-5|no-out"
    "bench_bad_kernel|--kernel: .*gauss|bench,--kernel,gauss|no-out"
    "resume_missing|--resume directory '.*nothing' does not exist|run,sod_shock,--resume,${cli_out}/nothing|no-out"
    "resume_empty|no complete snapshot to resume from in .*empty_run|run,sod_shock,--resume,${cli_out}/empty_run|no-out"
    "resume_with_set|--resume continues a run as it was configured: --config and --set cannot change it|run,sod_shock,--resume,${cli_out}/empty_run,--set,nx=16|no-out"
    "dry_run_restart|--dry-run sets up a fresh run|run,sod_shock,--dry-run,--restart,${cli_out}/foreign.h5|no-out"
    "params_unknown_key|unknown parameter 'foo'|params,sod_shock,--set,foo=1|no-out"
    "params_bad_dim|parameter 'dim' must be in|params,sod_shock,--set,dim=0|no-out"
    "render_bad_field|--field: .*speed|render,${cli_out}/foreign.h5,--out,${cli_out}/x.png,--field,speed|no-out"
    "render_foreign|not a readable HDF5 file|render,${cli_out}/foreign.h5,--out,${cli_out}/x.png|no-out"
    "compare_missing|cannot read '.*nothing.json'|compare,${cli_out}/nothing.json,${cli_out}/nothing.json|no-out"
    "compare_mixed|compare needs two result.json or two report.json|compare,${cli_out}/result_a.json,${cli_out}/report_a.json|no-out"
    "resume_and_restart|--restart excludes --resume|run,sod_shock,--restart,${cli_out}/foreign.h5,--resume,${cli_out}/empty_run|no-out")
  file(MAKE_DIRECTORY ${cli_out}/empty_run)
  foreach(case ${cli_cases})
    # "name|regex|arg,arg,...[|no-out]": fields split on |, arguments on commas.
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 regex)
    list(GET parts 2 arg_text)
    list(LENGTH parts n_parts)
    string(REPLACE "," ";" args "${arg_text}")
    if(n_parts EQUAL 3)
      list(APPEND args --out ${cli_out}/${name})
    endif()
    add_test(NAME cli.${name} COMMAND ${expect} "${regex}" $<TARGET_FILE:aprsph> ${args})
    set_tests_properties(cli.${name} PROPERTIES LABELS "unit;cli")
  endforeach()

  # Restart snapshots with one fault each (shared IDs, negative mass, zero h, NaN, counts) are
  # refused naming the dataset, and so are files that fault inside libhdf5 (fuzz/hdf5_faults);
  # --resume passes over a damaged newest snapshot.
  add_test(NAME cli.bad_restart_snapshots
    COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_bad_snapshots.py $<TARGET_FILE:aprsph> ${cli_out}/bad_snapshots
            ${PROJECT_SOURCE_DIR}/fuzz/hdf5_faults)
  set_tests_properties(cli.bad_restart_snapshots PROPERTIES LABELS "unit;cli")

  # kill -9 at a random step, then --resume; SIGTERM's last snapshot, then --resume: both end with
  # an uninterrupted run's bits (snapshots, conservation.csv, apr_ledger.csv, metrics).
  add_test(NAME cli.resume_after_kill
    COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_resume.py $<TARGET_FILE:aprsph> ${cli_out}/resume)
  set_tests_properties(cli.resume_after_kill PROPERTIES LABELS "unit;cli")

  # Restart through the command line: N steps + restart + N steps ends with the same bits.
  add_test(NAME cli.restart_bit_identical
    COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_restart.py $<TARGET_FILE:aprsph> ${cli_out}/restart)
  set_tests_properties(cli.restart_bit_identical PROPERTIES LABELS "unit;cli")

  # verify --reuse: a finished run is read back, a changed or failed one is run again.
  add_test(NAME cli.verify_reuse
    COMMAND bash ${PROJECT_SOURCE_DIR}/ci/check_verify_reuse $<TARGET_FILE:aprsph> ${cli_out}/verify_reuse)
  set_tests_properties(cli.verify_reuse PROPERTIES LABELS "unit;cli")

  # A run that goes wrong is reported as a failed run (exit 1), never a crash of the runner: the
  # density sum without its self term breaks the h-rho invariant at the first step of the 2D box.
  add_test(NAME cli.failed_run_reported
    COMMAND bash -c "out=$(\"$0\" verify --tier smoke --only apr_static_box --runs 'd2_*' --inject-defect density_no_self --out \"$1\" 2>&1); status=$?; test $status -eq 1 && grep -q 'run d2_l1_refine: invariants violated' <<< \"$out\""
            $<TARGET_FILE:aprsph> ${cli_out}/failed_run)
  set_tests_properties(cli.failed_run_reported PROPERTIES LABELS "unit;cli")

  # The snapshots open in h5py and in yt's Gadget-HDF5 loader without a converter.
  add_test(NAME cli.snapshot_readers
    COMMAND ${APRSPH_PYTHON} ${PROJECT_SOURCE_DIR}/ci/check_snapshot_readers.py $<TARGET_FILE:aprsph> ${cli_out}/readers)
  set_tests_properties(cli.snapshot_readers PROPERTIES LABELS "unit;cli")

  # Output of the newcomer's commands: params lists every key with value, type, range and meaning
  # after the dimension is applied; --dry-run prints the size and length of a run and writes nothing.
  set(expect_out ${PROJECT_SOURCE_DIR}/ci/expect_output)
  set(ok_cases
    "params_table|^key +value +type +unit +allowed +meaning@@^nx +128 +integer +particles +in \\[8, 1048576\\] +particles across@@^kernel +quintic +string +- +one of cubic, quintic@@^limiter_factor +4 +real +1 +in \\[2, 16\\], a power of two@@^t_end +0.2 +real +time +>= 0|params,sod_shock"
    "params_set|^dim\\* +3 +integer@@^sod_shock, dim 3|params,sod_shock,--set,dim=3"
    "params_dimension_default|^nx +[0-9]+ +integer|params,apr_static_box,--set,dim=3"
    "dry_run|particles +[0-9]+ at t = 0@@memory +[0-9.]+ [KM]iB@@first timestep +[0-9.e-]+@@expected steps +~[0-9]+@@particle updates|run,sod_shock,--dry-run,--out,${cli_out}/dry_run"
    "compare_results|^  nx +64 +128@@^rho_l1 +0.004 +0.002 +0.5@@^steps +100 +200 +2@@^wall_seconds +2 +2 +1|compare,${cli_out}/result_a.json,${cli_out}/result_b.json"
    "compare_reports|^sod_shock/rho_l1 +0.004 +0.04 +10 +pass -> FAIL@@^sod_shock/energy +1e-06 +2e-06 +2 +pass \\(value moved\\)@@^sod_shock/new_check .*only in B@@^4 checks: 1 changed verdict, 1 moved in value only, 1 in one report only|compare,${cli_out}/report_a.json,${cli_out}/report_b.json"
    "dry_run_apr|at most [0-9.e+]+ with the APR zone refined@@for the finest APR level|run,apr_static_box,--set,dim=2,--dry-run"
    "verify_runs|^\\[1/1\\] sod_shock/d1_apr_n256 ok@@^PASS +sod_shock +rho_l1_zone_apr_1d@@^SKIPPED +sod_shock +rho_l1_1d_n512 +d1_n512 +\\(--runs left its run out\\)@@^SKIPPED +sod_shock +order_1d +\\(problem\\)|verify,--tier,smoke,--only,sod_shock,--runs,d1_apr_n256,--no-report,--out,${cli_out}/verify_runs")
  foreach(case ${ok_cases})
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 regex)
    list(GET parts 2 arg_text)
    string(REPLACE "," ";" args "${arg_text}")
    add_test(NAME cli.${name} COMMAND ${expect_out} "${regex}" $<TARGET_FILE:aprsph> ${args})
    set_tests_properties(cli.${name} PROPERTIES LABELS "unit;cli")
  endforeach()
  # A dry run writes nothing: its --out directory is never made.
  add_test(NAME cli.dry_run_writes_nothing
    COMMAND bash -c "rm -rf \"$1\" && \"$0\" run sod_shock --dry-run --out \"$1\" >/dev/null && test ! -e \"$1\""
            $<TARGET_FILE:aprsph> ${cli_out}/dry_run_nothing)
  set_tests_properties(cli.dry_run_writes_nothing PROPERTIES LABELS "unit;cli")

  # render through the CLI: a 1D run's snapshot as a profile, a 2D APR run's as a map beside its levels.
  add_test(NAME cli.render
    COMMAND bash ${PROJECT_SOURCE_DIR}/ci/check_render $<TARGET_FILE:aprsph> ${cli_out}/render)
  set_tests_properties(cli.render PROPERTIES LABELS "unit;cli")

  # The Python report's own tests (pytest with Debian's interpreter).
  add_test(NAME report.pytest
    COMMAND ${APRSPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/report/tests
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/report)
  set_tests_properties(report.pytest PROPERTIES LABELS "unit;report"
    ENVIRONMENT "APRSPH_REFERENCE=$<TARGET_FILE:aprsph-reference>")

  # Every smoke report opened in headless Chromium (Debian's chromium, installed by ci/setup): fails if an
  # image does not load, a link points at no anchor or file of the report, or the console logs an error;
  # each report folder keeps report_screenshot.png. The smoke verifications are its fixtures.
  set(browser_dirs "")
  set(browser_fixtures "")
  foreach(stem ${problem_stems})
    set_tests_properties(verify.${stem}.smoke PROPERTIES FIXTURES_SETUP report_${stem})
    list(APPEND browser_dirs ${PROJECT_BINARY_DIR}/verify/smoke/${stem})
    list(APPEND browser_fixtures report_${stem})
  endforeach()
  add_test(NAME report.browser
    COMMAND ${APRSPH_PYTHON} -m aprsph_report.browser ${browser_dirs}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/report)
  set_tests_properties(report.browser PROPERTIES LABELS "report;browser"
    FIXTURES_REQUIRED "${browser_fixtures}")
endif()
