# DEM benchmarks (sim/dem): throughput, and the speed-against-error study.
granular_add_benchmark(bench_dem SOURCES bench_dem.cpp LIBS granular_dem)
add_executable(dem_speed_error dem_speed_error.cpp)
target_link_libraries(dem_speed_error PRIVATE granular_dem granular_warnings)
target_include_directories(dem_speed_error PRIVATE ${PROJECT_SOURCE_DIR})
# The sheared steady state that bench_dem and benchmarks/lammps/in.bench_state start from.
add_executable(dem_bench_state dem_bench_state.cpp)
target_link_libraries(dem_bench_state PRIVATE granular_dem granular_warnings)
target_include_directories(dem_bench_state PRIVATE ${PROJECT_SOURCE_DIR})
# The halo of a brick decomposition on the engine's own neighbour list (sim/dem/DESIGN-MPI.md).
add_executable(halo_count mpi/halo_count.cpp)
target_link_libraries(halo_count PRIVATE granular_dem granular_warnings)
target_include_directories(halo_count PRIVATE ${PROJECT_SOURCE_DIR})
