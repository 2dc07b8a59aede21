# compare/: the only place where sim/ and theory/ meet. Also owns the `granular` CLI.
add_library(granular_compare STATIC
  run_driver.cpp
  theory_quantities.cpp
  offline_analysis.cpp
  contact_harness.cpp
  sweep.cpp
  validation/tolerance.cpp
  validation/case_file.cpp
  validation/references.cpp
  validation/run_analysis.cpp
  validation/runner.cpp
  validation/report.cpp
  distributed/process_group.cpp
  distributed/task_farm.cpp
)
add_library(granular::compare ALIAS granular_compare)
target_link_libraries(granular_compare PUBLIC granular_core granular_theory granular_edmd granular_dem granular_io
  PRIVATE nlohmann_json::nlohmann_json granular_warnings)

add_custom_target(granular_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          "-DFALLBACK=${GRANULAR_VERSION}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "code version")
add_executable(granular
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  cli/main.cpp
  cli/run_command.cpp
  cli/validate_command.cpp
  cli/analyze_command.cpp
  cli/contact_command.cpp
  cli/theory_command.cpp
  cli/sweep_command.cpp
)
target_link_libraries(granular PRIVATE granular_compare granular_edmd granular_dem granular_io
  granular_theory CLI11::CLI11 nlohmann_json::nlohmann_json granular_warnings)
add_dependencies(granular granular_version)
set_target_properties(granular PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# validation (issue 4): case files are TOML; the effective-restitution quadrature uses Boost.Math.
target_link_libraries(granular_compare PRIVATE tomlplusplus::tomlplusplus Boost::headers)
if(GRANULAR_MPI)
  target_link_libraries(granular_compare PRIVATE MPI::MPI_C)
  # The C API only: OpenMPI and MPICH otherwise pull in their deprecated C++ bindings.
  target_compile_definitions(granular_compare PRIVATE GRANULAR_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
# validate locates data/validation and compare/report/make_figures.py in the source tree, or in
# PREFIX/share/granular once installed (cli::resource_root).
target_compile_definitions(granular PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

granular_pic_twin(granular_compare)

# The Python module `granular` (compare/python/granular_module.cpp): build/<preset>/python.
if(GRANULAR_PYTHON)
  pybind11_add_module(granular_python MODULE NO_EXTRAS python/granular_module.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
  add_dependencies(granular_python granular_version)
  set_target_properties(granular_python PROPERTIES OUTPUT_NAME granular
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(granular_python PRIVATE granular_compare_pic granular_warnings)
  # Debian's layout: PREFIX/lib/python3/dist-packages (on sys.path for /usr and /usr/local).
  install(TARGETS granular_python LIBRARY DESTINATION lib/python3/dist-packages)
endif()
