add_subdirectory(core)
add_subdirectory(edmd)
add_subdirectory(dem)
add_subdirectory(io)

# granular::sim: the engines, their observables and the I/O, for projects that link the toolkit
# (top-level CMakeLists.txt installs it with a CMake package config).
add_library(granular_sim INTERFACE)
add_library(granular::sim ALIAS granular_sim)
target_link_libraries(granular_sim INTERFACE granular_core granular_edmd granular_dem granular_io)
