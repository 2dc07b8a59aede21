# A project outside the toolkit that uses its installed package (tests/downstream/run.sh configures
# it against `cmake --install` of the build): find_package, link granular::theory and granular::sim.
cmake_minimum_required(VERSION 3.25)
project(granular_downstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(granular 0.1 CONFIG REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE granular::theory granular::sim)
