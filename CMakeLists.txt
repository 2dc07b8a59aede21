cmake_minimum_required(VERSION 3.25)
# C is required: FindHDF5 (COMPONENTS C) runs try_compile on a .c file.
project(granular VERSION 0.1.0 LANGUAGES C CXX)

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
