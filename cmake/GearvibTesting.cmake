# gearvib_add_test(NAME SOURCES... LIBS...): one GoogleTest executable, discovered by ctest.
function(gearvib_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GEARVIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GEARVIB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
