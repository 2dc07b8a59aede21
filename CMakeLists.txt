cmake_minimum_required(VERSION 3.25)
# C is required: FindHDF5 (COMPONENTS C) runs try_compile on a .c file.
project(granular VERSION 0.1.0 LANGUAGES C CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Build concerns only. Physics is never a build option: the scene decides.
option(GRANULAR_BUILD_TESTING "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(GRANULAR_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(GRANULAR_SANITIZERS "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANULAR_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
option(GRANULAR_NATIVE "Compile with -march=native (never required)" OFF)
option(GRANULAR_PYTHON "Build the Python module granular (pybind11)" ON)
# Extra flags for the libraries whose loops the unit tests spend their time in: sim/core (packings,
# observables) and the two engines. The asan preset builds the rest (theory, I/O, compare, the
# tests themselves) at -O0, where GCC's ASan+UBSan instrumentation compiles 2-5x faster than at
# -O1, and these at -O1, where the tests that quench packings, run the engines or analyse
# 10^4-particle states run 5-80x faster than at -O0.
set(GRANULAR_HOT_FLAGS "" CACHE STRING "Extra compile flags for sim/core, sim/edmd and sim/dem (the asan preset: -O1)")
set(GRANULAR_VERSION "" CACHE STRING
    "Code version recorded in outputs when the source tree is not its own git checkout")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS arkode cvode nvecserial)
find_package(GSL REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
# MPI spreads the runs of `granular validate` and `granular sweep` over ranks
# (compare/distributed); on by default when an MPI library is found. The one-process path
# never initialises MPI.
find_package(MPI COMPONENTS C QUIET)
option(GRANULAR_MPI "Distribute validate and sweep runs over MPI ranks" ${MPI_C_FOUND})
if(GRANULAR_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "GRANULAR_MPI is ON but no MPI library was found (Debian: libopenmpi-dev)")
endif()
if(GRANULAR_PYTHON)
  # Debian's interpreter: the first python3 on PATH may be another one without Debian's numpy.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
endif()

# granular_pic_twin(target): the same static library built again as position-independent code,
# for the Python module only (its dependencies mapped to their twins). The program and the
# benchmarks keep the non-PIC build: PIC cost 3-5 % of the event-driven engine's collisions per
# second in interleaved whole runs. Called at the end of each library's CMakeLists.txt (source
# file properties are directory-scoped, so the twin compiles every file alike).
function(granular_pic_twin t)
  if(NOT GRANULAR_PYTHON)
    return()
  endif()
  get_target_property(sources ${t} SOURCES)
  add_library(${t}_pic STATIC EXCLUDE_FROM_ALL ${sources})
  set_target_properties(${t}_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
  foreach(p INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS INTERFACE_INCLUDE_DIRECTORIES
            INTERFACE_COMPILE_DEFINITIONS)
    get_target_property(v ${t} ${p})
    if(v)
      set_property(TARGET ${t}_pic PROPERTY ${p} "${v}")
    endif()
  endforeach()
  get_target_property(libs ${t} LINK_LIBRARIES)
  set(mapped "")
  foreach(l IN LISTS libs)
    if(TARGET ${l}_pic)
      list(APPEND mapped ${l}_pic)
    else()
      list(APPEND mapped "${l}")
    endif()
  endforeach()
  target_link_libraries(${t}_pic PUBLIC ${mapped})
endfunction()

add_library(granular_warnings INTERFACE)
target_compile_options(granular_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${GRANULAR_WARNINGS_AS_ERRORS}>:-Werror>
  $<$<BOOL:${GRANULAR_NATIVE}>:-march=native>)
if(GRANULAR_SANITIZERS)
  target_compile_options(granular_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(granular_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(theory)
add_subdirectory(sim)
add_subdirectory(compare)

# ---- install: `cmake --install BUILD --prefix P` puts the libraries, headers, the program and a
# CMake package config, so another project does find_package(granular CONFIG REQUIRED) and links
# granular::theory and granular::sim (tests/downstream is such a project).
set(GRANULAR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/granular)
foreach(t theory core edmd dem io sim)
  set_target_properties(granular_${t} PROPERTIES EXPORT_NAME ${t})
endforeach()
install(TARGETS granular_theory granular_core granular_edmd granular_dem granular_io granular_sim
  EXPORT granularTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS granular RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY theory sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/granular
  FILES_MATCHING PATTERN "*.hpp")
# What `granular validate` reads, in the source tree's layout (cli::resource_root).
install(DIRECTORY data/validation data/scenes data/examples
  DESTINATION ${CMAKE_INSTALL_DATADIR}/granular/data)
install(FILES compare/report/make_figures.py DESTINATION ${CMAKE_INSTALL_DATADIR}/granular/compare/report)
install(EXPORT granularTargets NAMESPACE granular:: DESTINATION ${GRANULAR_CMAKE_DIR})
# The libraries are static: a consumer links their private dependencies too, so the config finds
# them again (the same packages as above).
file(RELATIVE_PATH GRANULAR_CONFIG_TO_BIN /p/${GRANULAR_CMAKE_DIR} /p/${CMAKE_INSTALL_BINDIR})
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/granularConfig.cmake @ONLY CONTENT [=[
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(SUNDIALS 6.4 COMPONENTS arkode cvode nvecserial)
find_dependency(GSL)
find_dependency(Boost 1.74)
find_dependency(HDF5 COMPONENTS C)
find_dependency(nlohmann_json 3.11)
find_dependency(tomlplusplus)
find_dependency(Threads)
include("${CMAKE_CURRENT_LIST_DIR}/granularTargets.cmake")
get_filename_component(granular_PROGRAM "${CMAKE_CURRENT_LIST_DIR}/@GRANULAR_CONFIG_TO_BIN@/granular" ABSOLUTE)
]=])
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granularConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granularConfig.cmake
  ${PROJECT_BINARY_DIR}/granularConfigVersion.cmake DESTINATION ${GRANULAR_CMAKE_DIR})

if(GRANULAR_BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRANULAR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# `cmake --build --preset demo` runs the default scene (README quick start).
add_custom_target(demo
  COMMAND $<TARGET_FILE:granular> run ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/default.toml
          --out ${CMAKE_BINARY_DIR}/demo-output
  DEPENDS granular USES_TERMINAL
  COMMENT "Running data/scenes/default.toml")
