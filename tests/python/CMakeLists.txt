# The Python module against the CLI (pytest from Debian's python3; the module from this build).
add_test(NAME python_module_pytest
  COMMAND /usr/bin/python3 -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test_module.py
          --granular $<TARGET_FILE:granular> -q -p no:cacheprovider)
set_tests_properties(python_module_pytest PROPERTIES LABELS regression TIMEOUT 300
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python")
# The example script (data/examples/phi_sweep.py) runs, in its quick form.
add_test(NAME example_phi_sweep
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/data/examples/phi_sweep.py --quick
          --out ${CMAKE_CURRENT_BINARY_DIR}/phi_sweep_quick)
set_tests_properties(example_phi_sweep PROPERTIES LABELS regression TIMEOUT 300
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg")
