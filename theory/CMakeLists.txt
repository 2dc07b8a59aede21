# Kinetic theory (issue 3). Never links sim/. Public headers expose only the standard library;
# SUNDIALS, GSL and Boost.Math stay in the .cpp files and the internal numerics/ and detail/ headers.
add_library(granular_theory STATIC
  detail/checks.cpp
  numerics/sundials.cpp
  numerics/cvode_bdf.cpp
  numerics/erk_dormand_prince.cpp
  numerics/newton.cpp
  numerics/gauss_legendre.cpp
  radial_distribution.cpp
  simple_shear.cpp
  gaussian_closure.cpp
  diffusion.cpp
  mixture.cpp
  mixing_series.cpp
  drift_diffusion.cpp
  contact.cpp
  cooling.cpp
)
add_library(granular::theory ALIAS granular_theory)
target_include_directories(granular_theory PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/granular>)
target_link_libraries(granular_theory PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial GSL::gsl Boost::headers $<BUILD_INTERFACE:granular_warnings>)

granular_pic_twin(granular_theory)
