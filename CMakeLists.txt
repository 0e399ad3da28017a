cmake_minimum_required(VERSION 3.18)
project(gearvib VERSION 0.1.0 LANGUAGES CXX)

# C++17 project-wide: deal.II's setup forces it on its targets (../shared/STYLE.md).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(FeatureSummary)
option(GEARVIB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GEARVIB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GEARVIB_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
add_feature_info(tests GEARVIB_BUILD_TESTS "GoogleTest suite (ctest)")
add_feature_info(benchmarks GEARVIB_BUILD_BENCHMARKS "Google Benchmark programs in bench/")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# 256-bit reference solves of the stability suite (Debian libmpfrc++-dev, MPFR, GMP).
find_path(MPREAL_INCLUDE_DIR mpreal.h)
find_library(MPFR_LIBRARY mpfr)
find_library(GMP_LIBRARY gmp)
if(MPREAL_INCLUDE_DIR AND MPFR_LIBRARY AND GMP_LIBRARY)
  set(GEARVIB_HAVE_MPFR ON)
else()
  set(GEARVIB_HAVE_MPFR OFF)
endif()
add_feature_info(mpfr GEARVIB_HAVE_MPFR "256-bit reference of the stability suite (libmpfrc++-dev)")

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(lumped)
add_subdirectory(compare)
add_subdirectory(fem)
add_subdirectory(apps/gearvib)

if(GEARVIB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(cmake/GearvibTesting.cmake)
  add_subdirectory(tests)
endif()

if(GEARVIB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(GEARVIB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES PACKAGES_FOUND PACKAGES_NOT_FOUND)
