# Tests that meet sim/ and theory/ or drive whole runs (lead).
granular_add_test(edmd_validation_test SOURCES edmd_validation_test.cpp LIBS granular_edmd
  LABELS validation)
granular_add_test(restart_test SOURCES restart_test.cpp LIBS granular_compare granular_io
  nlohmann_json::nlohmann_json LABELS regression)
