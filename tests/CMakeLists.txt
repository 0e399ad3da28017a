gearvib_add_test(lumped_tests
  SOURCES
    lumped/scene_reader_test.cpp
    lumped/mesh_spring_test.cpp
    lumped/timoshenko_test.cpp
    lumped/modes_test.cpp
    lumped/classify_test.cpp
    lumped/test_scenes.cpp
  LIBS gearvib::lumped)
gearvib_add_test(compare_tests SOURCES compare/mac_test.cpp LIBS gearvib::compare)
gearvib_add_test(cli_tests SOURCES apps/cli_test.cpp LIBS gearvib::lumped)
target_compile_definitions(cli_tests PRIVATE GEARVIB_EXECUTABLE="$<TARGET_FILE:gearvib>")
add_dependencies(cli_tests gearvib)

# A second implementation of the lumped model in pure Python (eq. 3 term by term, explicit T,
# Jacobi eigenvalues), against `gearvib modes --json` on random scenes.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME LumpedReference.RandomScenesAgreeTo1e-8
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reference/lumped_reference.py
                   $<TARGET_FILE:gearvib> 40 2026)
else()
  message(WARNING "python3 not found: the independent lumped reference test is skipped")
endif()
