# gearvib_add_test(NAME [OWN_MAIN] SOURCES... LIBS... [ENVIRONMENT VAR=VALUE...]): one GoogleTest
# executable, discovered by ctest, each test run with ENVIRONMENT; with OWN_MAIN its sources
# bring main() (the FE tests: fem/fem_test_main.cpp).
function(gearvib_add_test name)
  cmake_parse_arguments(ARG "OWN_MAIN" "" "SOURCES;LIBS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_OWN_MAIN)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  endif()
  target_compile_definitions(${name} PRIVATE
    GEARVIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GEARVIB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_ENVIRONMENT)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${ARG_ENVIRONMENT}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
