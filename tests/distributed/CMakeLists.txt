# granular sweep and validate over real MPI ranks (issue 15): pytest from Debian's python3 against
# the program, with Debian's OpenMPI (mpirun --oversubscribe, the root flags set in the test).
if(GRANULAR_MPI)
  find_program(GRANULAR_MPIRUN NAMES mpirun mpiexec)
  if(GRANULAR_MPIRUN)
    add_test(NAME mpi_sweep_pytest
      COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_sweep.py
              --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
    # RUN_SERIAL: the kill tests time a rank's silence; they start 2-3 ranks on the 2 cores.
    set_tests_properties(mpi_sweep_pytest PROPERTIES LABELS regression TIMEOUT 600 RUN_SERIAL TRUE
      ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
  endif()
endif()
