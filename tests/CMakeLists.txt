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
