add_library(granular_edmd STATIC
  engine.cpp
  reference_engine.cpp
  scan_kernel.cpp
)
add_library(granular::edmd ALIAS granular_edmd)
target_link_libraries(granular_edmd PUBLIC granular_core Boost::headers GSL::gsl PRIVATE $<BUILD_INTERFACE:granular_warnings>)
# sqrt in the collision scan never sees a negative argument: without errno handling it compiles to
# a single instruction, with no error branch or library call. Nothing reads the floating-point
# exception flags, so the compiler may also select between FP values without branches
# (-fno-trapping-math; results are unchanged, +3 % at N = 1e4).
set_source_files_properties(engine.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# The two scan kernels must round alike in every build, also with GRANULAR_NATIVE (FMA): no
# contraction of a * b + c.
set_source_files_properties(scan_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")

target_compile_options(granular_edmd PRIVATE ${GRANULAR_HOT_FLAGS})

granular_pic_twin(granular_edmd)
