# A model-verification test of another project, built against an installed gearvib:
#   cmake -S examples/verification -B build-verification -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-verification && ctest --test-dir build-verification
# (scripts/check-install.sh does this against a fresh install prefix; CI runs it.)
cmake_minimum_required(VERSION 3.18)
project(gearvib_verification LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(gearvib 0.1 REQUIRED COMPONENTS lumped studies)
find_package(GTest REQUIRED)

set(GEARVIB_SCENE "${CMAKE_CURRENT_SOURCE_DIR}/../../scenes/n1_spur_pair.toml"
    CACHE FILEPATH "The scene the verification test checks")

add_executable(verify_n1_spur_pair verify_n1_spur_pair_test.cpp)
target_link_libraries(verify_n1_spur_pair PRIVATE gearvib::studies GTest::gtest_main)
target_compile_definitions(verify_n1_spur_pair PRIVATE GEARVIB_SCENE="${GEARVIB_SCENE}")

enable_testing()
include(GoogleTest)
gtest_discover_tests(verify_n1_spur_pair DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
