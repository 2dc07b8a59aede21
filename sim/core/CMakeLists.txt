add_library(granular_core STATIC
  scene.cpp
  observables/basic_observables.cpp
)
add_library(granular::core ALIAS granular_core)
target_include_directories(granular_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granular_core PUBLIC Eigen3::Eigen PRIVATE granular_warnings)
