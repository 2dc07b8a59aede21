add_library(granular_core STATIC
  scene.cpp
  lattice.cpp
  packing.cpp
  state_check.cpp
  walls.cpp
  observables/basic_observables.cpp
  observables/block_averager.cpp
  observables/least_squares.cpp
  observables/layer_profiles.cpp
  observables/velocity_pdf.cpp
  observables/bond_order.cpp
  observables/displacement.cpp
  observables/mixing.cpp
  observables/free_times.cpp
  observables/structure_factor.cpp
  observables/wall_stress.cpp
  observables/wavelet.cpp
  observables/signal_pdf.cpp
  observables/stick_slip.cpp
  observables/shear_band.cpp
)
add_library(granular::core ALIAS granular_core)
target_include_directories(granular_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/granular>)
target_link_libraries(granular_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:granular_warnings> Boost::headers GSL::gsl)
target_compile_options(granular_core PRIVATE ${GRANULAR_HOT_FLAGS})

granular_pic_twin(granular_core)
