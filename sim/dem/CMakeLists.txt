# DEM engine (issue 5). Sources are listed explicitly.
add_library(granular_dem STATIC
  model_params.cpp
  dopri5.cpp
  binary_collision.cpp
  neighbour_list.cpp
  wall_list.cpp
  initial_state.cpp
  make_engine.cpp
  engine_linear.cpp
  engine_hertz.cpp
  engine_hertz_restitution.cpp
  clusters.cpp
  thread_team.cpp
)
add_library(granular::dem ALIAS granular_dem)
target_link_libraries(granular_dem PUBLIC granular_core
  PRIVATE SUNDIALS::arkode SUNDIALS::nvecserial Boost::headers Threads::Threads $<BUILD_INTERFACE:granular_warnings>)

target_compile_options(granular_dem PRIVATE ${GRANULAR_HOT_FLAGS})

granular_pic_twin(granular_dem)
