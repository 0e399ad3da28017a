add_executable(bench_modes bench_modes.cpp)
target_link_libraries(bench_modes PRIVATE gearvib::lumped benchmark::benchmark)
target_include_directories(bench_modes PRIVATE ${PROJECT_SOURCE_DIR}/tests/lumped)
target_sources(bench_modes PRIVATE ${PROJECT_SOURCE_DIR}/tests/lumped/test_scenes.cpp)
