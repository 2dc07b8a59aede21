# granular sweep on one process: stopped and continued, tables, refusals; the report of a
# validate --only selection (pytest, Debian's python3).
add_test(NAME sweep_pytest
  COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py
          ${CMAKE_CURRENT_SOURCE_DIR}/test_validate_report.py
          --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
set_tests_properties(sweep_pytest PROPERTIES LABELS regression TIMEOUT 300
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# granular sweep and validate over real MPI ranks (issue 15): pytest from Debian's python3 against
# the program, with Debian's OpenMPI (mpirun --oversubscribe, the root flags set in the test).
if(GRANULAR_MPI)
  find_program(GRANULAR_MPIRUN NAMES mpirun mpiexec)
  if(GRANULAR_MPIRUN)
    add_test(NAME mpi_sweep_pytest
      COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_sweep.py
              --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
    # The kill tests start 2-3 ranks on the 2 cores; a live rank's heartbeat (every 2 s, from a
    # thread that otherwise sleeps) keeps well inside their 5 s timeout beside other tests.
    set_tests_properties(mpi_sweep_pytest PROPERTIES LABELS regression TIMEOUT 600
      ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
  endif()
endif()
if(GRANULAR_MPI AND GRANULAR_MPIRUN)
  # The Slurm example runs outside Slurm too (2 ranks here), in its quick form.
  add_test(NAME example_slurm_sweep
    COMMAND bash -c "rm -rf slurm_sweep_quick && OUT=$PWD/slurm_sweep_quick GRANULAR=$<TARGET_FILE:granular> SCENE=${PROJECT_SOURCE_DIR}/data/scenes/default.toml bash ${PROJECT_SOURCE_DIR}/data/examples/slurm_sweep.sh --quick && test $(grep -c ',done,' slurm_sweep_quick/sweep.csv) -eq 36")
  set_tests_properties(example_slurm_sweep PROPERTIES LABELS regression TIMEOUT 300)
endif()
