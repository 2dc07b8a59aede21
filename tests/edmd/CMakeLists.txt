# tests for edmd: one granular_add_test per test file.
granular_add_test(prediction_test SOURCES prediction_test.cpp
  LIBS Eigen3::Eigen Boost::headers GSL::gsl LABELS unit)
granular_add_test(wall_collision_test SOURCES wall_collision_test.cpp
  LIBS Eigen3::Eigen LABELS unit)
granular_add_test(cell_rows_test SOURCES cell_rows_test.cpp LIBS Eigen3::Eigen LABELS unit)

# Engine tests (lead): unit + hard cases.
granular_add_test(edmd_engine_test SOURCES engine_test.cpp LIBS granular_edmd LABELS unit)
granular_add_test(scan_kernel_test SOURCES scan_kernel_test.cpp LIBS granular_edmd LABELS unit)
granular_add_test(reference_walls_test SOURCES reference_walls_test.cpp LIBS granular_edmd
  LABELS unit)
granular_add_test(bounded_engine_test SOURCES bounded_engine_test.cpp LIBS granular_edmd
  LABELS unit)
granular_add_test(settling_test SOURCES settling_test.cpp LIBS granular_edmd LABELS hard)
