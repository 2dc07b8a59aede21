# tests for core (observables); all tier T0, fast.
foreach(t IN ITEMS block_averager blocking layer_profiles velocity_pdf bond_order displacement mixing
               free_times structure_factor wavelet signal_pdf stick_slip shear_band)
  granular_add_test(core_${t}_test SOURCES ${t}_test.cpp LIBS granular_core LABELS unit)
endforeach()
granular_add_test(core_state_check_test SOURCES state_check_test.cpp LIBS granular_core
  LABELS unit)
granular_add_test(core_walls_test SOURCES walls_test.cpp LIBS granular_core LABELS unit)
granular_add_test(core_packing_test SOURCES packing_test.cpp LIBS granular_core LABELS unit)
