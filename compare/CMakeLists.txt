# compare/: the only place where sim/ and theory/ meet. Also owns the `granular` CLI.
add_library(granular_compare STATIC
  statistics.cpp
  run_driver.cpp
)
add_library(granular::compare ALIAS granular_compare)
target_link_libraries(granular_compare PUBLIC granular_core granular_theory granular_edmd granular_dem granular_io
  PRIVATE nlohmann_json::nlohmann_json granular_warnings)

add_executable(granular
  cli/main.cpp
  cli/run_command.cpp
)
target_compile_definitions(granular PRIVATE GRANULAR_VERSION="${GRANULAR_GIT_DESCRIBE}")
target_link_libraries(granular PRIVATE granular_compare granular_edmd granular_dem granular_io
  granular_theory CLI11::CLI11 nlohmann_json::nlohmann_json granular_warnings)
set_target_properties(granular PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
