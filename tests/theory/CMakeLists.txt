# Tests for theory/ (granular::theory). Fast: both executables run in the default suite.
granular_add_test(theory_unit_tests
  SOURCES radial_distribution_test.cpp simple_shear_test.cpp gaussian_closure_test.cpp
          diffusion_cooling_test.cpp mixing_series_test.cpp mixture_test.cpp
  LIBS granular_theory
  LABELS unit)
# Table reproduction and internal consistency (PDE vs series, ODE vs closed form): label
# `validation`, fast (well under a second), so they run by default.
granular_add_test(theory_validation_tests
  SOURCES theory_tables_test.cpp contact_test.cpp drift_diffusion_test.cpp
  LIBS granular_theory
  LABELS validation)
# The `granular theory` verb, tested in-process (compiles the command source directly so that it
# does not depend on the rest of the `granular` executable).
granular_add_test(theory_cli_tests
  SOURCES theory_cli_test.cpp ${PROJECT_SOURCE_DIR}/compare/cli/theory_command.cpp
          ${PROJECT_SOURCE_DIR}/compare/theory_quantities.cpp
  LIBS granular_theory CLI11::CLI11 nlohmann_json::nlohmann_json
  LABELS unit)
