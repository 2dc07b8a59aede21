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

# The engines' force loops (contact/verlet_contact.hpp): square roots without errno, so that four
# of them become one vector instruction, and selects without FP-trap semantics (the project
# never reads errno and enables no trap; results are unchanged). -Wno-psabi: the kernel's 32-byte
# vectors are passed only between always-inlined functions, so GCC's note that their calling
# convention differs without AVX never applies.
set_source_files_properties(engine_linear.cpp engine_hertz.cpp engine_hertz_restitution.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-Wno-psabi")
