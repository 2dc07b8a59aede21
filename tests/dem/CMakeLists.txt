# tests for dem (sim/dem). Tiers: unit = kernels; validation = analytic physics (fast);
# validation;slow = long runs.
granular_add_test(dem_contact_kernels_test SOURCES contact_kernels_test.cpp
  LIBS granular_dem LABELS unit)
granular_add_test(dem_binary_collision_test SOURCES binary_collision_test.cpp
  LIBS granular_dem LABELS validation)
granular_add_test(dem_hertz_restitution_test SOURCES hertz_restitution_test.cpp
  LIBS granular_dem GSL::gsl LABELS validation)
granular_add_test(dem_engine_test SOURCES engine_test.cpp
  LIBS granular_dem LABELS "unit;validation")
granular_add_test(dem_thread_team_test SOURCES thread_team_test.cpp LIBS granular_dem
  LABELS unit)
granular_add_test(dem_clusters_test SOURCES clusters_test.cpp LIBS granular_dem LABELS unit)
granular_add_test(dem_theory_reference_test SOURCES theory_reference_test.cpp
  LIBS granular_dem granular_theory LABELS validation)
granular_add_test(dem_walls_test SOURCES walls_test.cpp LIBS granular_dem
  LABELS "unit;validation")
