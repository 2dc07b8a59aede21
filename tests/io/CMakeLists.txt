# tests for io: HDF5 layer, H5MD writer, checkpoints (the scene-file tests are added by their owner)
# The H5MD and checkpoint tests read files back with the plain HDF5 C API, hence hdf5::hdf5.
granular_add_test(test_io_hdf5
  SOURCES test_hdf5.cpp
  LIBS granular::io hdf5::hdf5
  LABELS unit)
granular_add_test(test_io_checkpoint
  SOURCES test_checkpoint.cpp
  LIBS granular::io hdf5::hdf5
  LABELS unit)
granular_add_test(test_io_h5md_writer
  SOURCES test_h5md_writer.cpp
  LIBS granular::io hdf5::hdf5
  LABELS unit)
granular_add_test(scene_file_test
  SOURCES scene_file_test.cpp
  LIBS granular::io
  LABELS unit)
target_compile_definitions(scene_file_test PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Seeded one-value mutations of data/scenes/*.toml run through `granular run` (no crash, no hang,
# an error names the mutated key). Debian's python3 explicitly: the script needs only the stdlib.
add_test(NAME scene_fuzz
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scene_fuzz_test.py
          $<TARGET_FILE:granular> ${PROJECT_SOURCE_DIR} 400 20020)
set_tests_properties(scene_fuzz PROPERTIES LABELS fuzz TIMEOUT 180)
# `granular analyze FILE.h5 export` read back by ASE (extended XYZ, LAMMPS dump) against the
# H5MD frames read with h5py, and the H5MD file read by MDAnalysis: pytest from Debian's python3
# (python3-pytest, python3-ase, python3-mdanalysis).
add_test(NAME frame_export_pytest
  COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_frame_export.py
          --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
set_tests_properties(frame_export_pytest PROPERTIES LABELS regression TIMEOUT 120
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
granular_add_test(test_io_frame_export
  SOURCES test_frame_export.cpp
  LIBS granular::io
  LABELS unit)
granular_add_test(test_io_particle_file
  SOURCES test_particle_file.cpp
  LIBS granular::io
  LABELS unit)
granular_add_test(test_io_atomic_file
  SOURCES test_atomic_file.cpp
  LIBS granular::io
  LABELS unit)
# End to end on a full tmpfs (skips where mounting is not allowed).
granular_add_test(test_io_cli_full_disk
  SOURCES test_cli_full_disk.cpp
  LIBS granular::core
  LABELS unit)
add_dependencies(test_io_cli_full_disk granular)
target_compile_definitions(test_io_cli_full_disk PRIVATE GRANULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRANULAR_BINARY="$<TARGET_FILE:granular>")
# Runs from states of other codes (initial.from): a LAMMPS write_data file, ASE's extended XYZ.
add_test(NAME particle_import_pytest
  COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_particle_import.py
          --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
set_tests_properties(particle_import_pytest PROPERTIES LABELS regression TIMEOUT 120
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
