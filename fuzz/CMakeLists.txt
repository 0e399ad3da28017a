# Built only with clang and -DGEARVIB_BUILD_FUZZERS=ON (scripts/fuzz-scene.sh does both).
add_executable(scene_fuzzer scene_fuzzer.cpp)
target_link_libraries(scene_fuzzer PRIVATE gearvib::lumped)
target_compile_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
