add_library(granular_edmd STATIC
  engine.cpp
  reference_engine.cpp
)
add_library(granular::edmd ALIAS granular_edmd)
target_link_libraries(granular_edmd PUBLIC granular_core Boost::headers GSL::gsl PRIVATE granular_warnings)
