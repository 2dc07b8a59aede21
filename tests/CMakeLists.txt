include(GoogleTest)
# granular_unit_tests: every executable that holds tests labelled `unit`, and the program the
# labelled shell tests run. The sanitizer stage of CI builds this target only (the `asan` build
# preset); the executables it leaves out register a `<name>_NOT_BUILT` test without labels,
# which the label filter of the `asan` test preset skips.
add_custom_target(granular_unit_tests)
add_dependencies(granular_unit_tests granular)

# granular_add_test(<name> SOURCES ... LIBS ... LABELS ...)
# Labels: unit | regression | validation | slow. The default test preset excludes `slow`.
function(granular_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main granular_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  if("unit" IN_LIST T_LABELS)
    add_dependencies(granular_unit_tests ${name})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(edmd)
add_subdirectory(dem)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(compare)
add_subdirectory(distributed)

# `cmake --install` of this build, and a downstream project built against the installed package.
add_test(NAME install_downstream
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_downstream PROPERTIES LABELS regression TIMEOUT 300)
if(GRANULAR_PYTHON)
  add_subdirectory(python)
endif()
