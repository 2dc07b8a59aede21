# Tests that meet sim/ and theory/ or drive whole runs (lead).
granular_add_test(edmd_validation_test SOURCES edmd_validation_test.cpp LIBS granular_edmd
  LABELS validation)
granular_add_test(restart_test SOURCES restart_test.cpp LIBS granular_compare granular_io
  nlohmann_json::nlohmann_json LABELS regression)

# CLI: bad input exits non-zero, names the key, and writes nothing.
add_test(NAME cli_bad_input_writes_nothing
  COMMAND bash -c "out=$(mktemp -d)/never; ! $<TARGET_FILE:granular> run ${PROJECT_SOURCE_DIR}/data/scenes/default.toml --set collision.e0=1.5 --out $out 2>err.txt && grep -q collision.e0 err.txt && test ! -e $out")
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
