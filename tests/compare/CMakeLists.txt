# Tests that meet sim/ and theory/ or drive whole runs (lead).
granular_add_test(edmd_validation_test SOURCES edmd_validation_test.cpp LIBS granular_edmd
  LABELS validation)
granular_add_test(restart_test SOURCES restart_test.cpp LIBS granular_compare granular_io
  nlohmann_json::nlohmann_json LABELS regression)

# CLI: bad input exits non-zero, names the key, and writes nothing.
add_test(NAME cli_bad_input_writes_nothing
  COMMAND bash -c "t=$(mktemp -d) && trap \"rm -rf $t\" EXIT && out=$t/never; ! $<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --set collision.e0=1.5 --out $out 2>err.txt && grep -q collision.e0 err.txt && test ! -e $out")
set_tests_properties(cli_bad_input_writes_nothing PROPERTIES LABELS unit)
add_test(NAME cli_run_tiny_scene
  COMMAND bash -c "$<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --set particles.count=300 --set run.duration_strain=2 --set run.equilibration_strain=1 --quiet | grep -q T_star")
set_tests_properties(cli_run_tiny_scene PROPERTIES LABELS unit)

# Validation suite (issue 4): case files, tolerances, cache/resume, and real quick cases.
granular_add_test(validation_tolerance_test SOURCES validation_tolerance_test.cpp
  LIBS granular_compare granular_theory LABELS unit)
granular_add_test(validation_case_file_test SOURCES validation_case_file_test.cpp
  LIBS granular_compare LABELS unit)
target_compile_definitions(validation_case_file_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
granular_add_test(validation_cache_test SOURCES validation_cache_test.cpp
  LIBS granular_compare LABELS unit)
granular_add_test(validation_quick_case_test SOURCES validation_quick_case_test.cpp
  LIBS granular_compare LABELS validation)
target_compile_definitions(validation_quick_case_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Real SIGINT/SIGTERM against the binary: bit-for-bit resume, prompt stop in the melt stage.
add_test(NAME cli_signal_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_signal_test.sh $<TARGET_FILE:granular> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_signal_resume PROPERTIES LABELS regression TIMEOUT 300)

# The code version comes from git only when the source tree is its own checkout.
add_test(NAME code_version_only_from_own_checkout
  COMMAND bash -c "d=$(mktemp -d) && trap \"rm -rf $d\" EXIT && ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/compare -DOUT=$d/v.cpp -P ${PROJECT_SOURCE_DIR}/compare/cli/version.cmake && grep -q unknown $d/v.cpp && ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/compare -DFALLBACK=1.2.3 -DOUT=$d/w.cpp -P ${PROJECT_SOURCE_DIR}/compare/cli/version.cmake && grep -q 1.2.3 $d/w.cpp")
set_tests_properties(code_version_only_from_own_checkout PROPERTIES LABELS unit)

# `--set k=v SCENE` leaves SCENE to the positional argument; --quiet with --out prints nothing.
add_test(NAME cli_set_before_scene_and_quiet
  COMMAND bash -c "d=$(mktemp -d) && trap \"rm -rf $d\" EXIT && $<TARGET_FILE:granular> run --set particles.count=300 --set run.duration_strain=1 --set run.equilibration_strain=0.5 ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --out $d/o --quiet > $d/stdout && test ! -s $d/stdout && grep -q T_star $d/o/summary.json")
set_tests_properties(cli_set_before_scene_and_quiet PROPERTIES LABELS unit)

# --resume takes its scene from the checkpoint: a SCENE file beside it, or --set of a key that
# fixes the physics, is refused before anything runs.
add_test(NAME cli_resume_refuses_contradictions
  COMMAND bash -c "d=$(mktemp -d) && trap \"rm -rf $d\" EXIT && $<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --set particles.count=300 --set run.duration_strain=1 --set run.equilibration_strain=0.5 --out $d/a --quiet && ! $<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --resume $d/a/checkpoint.h5 2>$d/e1 && grep -q 'not both' $d/e1 && ! $<TARGET_FILE:granular> run --resume $d/a/checkpoint.h5 --set particles.count=500 --set run.duration_strain=2 2>$d/e2 && grep -q 'particles.count' $d/e2 && ! $<TARGET_FILE:granular> run --resume $d/a/checkpoint.h5 --out $d/a 2>$d/e3 && grep -q 'checkpoint' $d/e3 && $<TARGET_FILE:granular> run --resume $d/a/checkpoint.h5 --set run.duration_strain=2 --out $d/a --quiet && test -e $d/a/trajectory_part2.h5")
set_tests_properties(cli_resume_refuses_contradictions PROPERTIES LABELS unit)

# Progress lines show T* during equilibration (it read 0 before production).
add_test(NAME cli_progress_lines
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_progress_test.sh $<TARGET_FILE:granular> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_progress_lines PROPERTIES LABELS unit)
granular_add_test(bounded_analysis_test SOURCES bounded_analysis_test.cpp
  LIBS granular_compare nlohmann_json::nlohmann_json LABELS regression)

# analyze msd between walls: the tracers are the central slab by default.
add_test(NAME cli_analyze_bounded_msd_tracers
  COMMAND bash -c "d=$(mktemp -d) && trap \"rm -rf $d\" EXIT && $<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/bounded_fig10.toml --set particles.count=1500 --set run.equilibration_strain=0 --set run.duration_strain=10 --set output.snapshot_interval_strain=0.5 --out $d/r --quiet > /dev/null && $<TARGET_FILE:granular> analyze $d/r/trajectory.h5 msd --json > $d/m.json && grep -q '\"tracer_slab\": 0.1' $d/m.json && $<TARGET_FILE:granular> analyze $d/r/trajectory.h5 msd --tracer-slab 0 --json > $d/a.json && ! grep -q tracer_slab $d/a.json")
set_tests_properties(cli_analyze_bounded_msd_tracers PROPERTIES LABELS regression TIMEOUT 120)
granular_add_test(handover_test SOURCES handover_test.cpp
  LIBS granular_compare granular::io LABELS regression)
target_compile_definitions(handover_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# analyze pdf | cwt of signals: a CSV test signal and a run's wall stress.
add_test(NAME cli_analyze_signals
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_signal_test.sh $<TARGET_FILE:granular> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_analyze_signals PROPERTIES LABELS regression TIMEOUT 120)

# Standard errors against the seed-to-seed scatter of short runs (blocking analysis).
granular_add_test(error_bars_test SOURCES error_bars_test.cpp
  LIBS granular_compare granular::io nlohmann_json::nlohmann_json LABELS validation)
target_compile_definitions(error_bars_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The run scheduler of validate and sweep (issue 15): the one-process path; the MPI path below.
granular_add_test(task_farm_test SOURCES task_farm_test.cpp LIBS granular_compare LABELS unit)
target_compile_definitions(task_farm_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The report's figure script on synthetic run records (pytest, Debian's python3 with matplotlib).
add_test(NAME report_figures_pytest
  COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_make_figures.py -q -p no:cacheprovider)
set_tests_properties(report_figures_pytest PROPERTIES LABELS regression TIMEOUT 120
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
