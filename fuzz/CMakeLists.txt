# Built only with clang and -DGEARVIB_BUILD_FUZZERS=ON (scripts/fuzz.sh does both).
add_executable(scene_fuzzer scene_fuzzer.cpp)
target_link_libraries(scene_fuzzer PRIVATE gearvib::lumped)
target_compile_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
# The MSH reader without deal.II: its two sources compiled here, on the lumped library.
add_executable(msh_fuzzer msh_fuzzer.cpp ${PROJECT_SOURCE_DIR}/fem/src/read_msh.cpp ${PROJECT_SOURCE_DIR}/fem/src/mesh_data.cpp)
target_include_directories(msh_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/fem/include)
target_link_libraries(msh_fuzzer PRIVATE gearvib::lumped)
target_compile_options(msh_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(msh_fuzzer PRIVATE -fsanitize=fuzzer)
