cmake_minimum_required(VERSION 3.18)
project(gearvib VERSION 0.1.0 LANGUAGES CXX)

# C++17 project-wide: deal.II's setup forces it on its targets (docs/fem.md).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(FeatureSummary)
include(GNUInstallDirs)
option(GEARVIB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GEARVIB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GEARVIB_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
add_feature_info(tests GEARVIB_BUILD_TESTS "GoogleTest suite (ctest)")
option(GEARVIB_BUILD_PYTHON "Build the Python module gearvib (needs pybind11, python3-dev, numpy)" ON)
add_feature_info(benchmarks GEARVIB_BUILD_BENCHMARKS "benchmark programs in bench/ (Google Benchmark ones when found)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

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

# Hidden symbols: the programs export no template instances of their own. libgmsh calls Eigen
# templates (compute_inverse of a Map) through its PLT, so an exported instance of the same name
# from our objects, built from another Eigen, would interpose on Gmsh's and corrupt its heap
# (seen as "double free" in setOrder(2) on curved meshes).
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
# The static libraries also go into the Python module (a shared object) and into other projects'
# shared libraries: position-independent code everywhere.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 flags Eigen's AVX-512 intrinsics as maybe-uninitialized (a known false positive).
  add_compile_options(-Wno-maybe-uninitialized)
endif()
# The response kernel picks AVX2 + FMA or AVX-512 at run time in every build
# (lumped/src/receptance_kernel.cpp). AVX2 and FMA for everything else (Eigen's dense kernels;
# docs/benchmarks.md measures the gain) only when asked: binaries built with them crash with an
# illegal instruction on a CPU without them, so a default build runs on any x86-64.
# `-DGEARVIB_VECTORIZE=ON` adds them when the building machine has them (for binaries that run
# where they are built). AVX-512 is left out of this: GCC 12 miscompiles-or-warns on Eigen 3.4's
# AVX-512 paths.
option(GEARVIB_VECTORIZE "Use AVX2 and FMA when this machine has them (the binaries then need such a CPU)" OFF)
if(GEARVIB_VECTORIZE AND EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo GEARVIB_CPUINFO)
  if(GEARVIB_CPUINFO MATCHES " avx2" AND GEARVIB_CPUINFO MATCHES " fma")
    add_compile_options(-mavx2 -mfma)
    set(GEARVIB_AVX2 ON)
  endif()
endif()
add_feature_info(avx2 GEARVIB_AVX2 "AVX2 and FMA code paths (-DGEARVIB_VECTORIZE=ON)")

add_subdirectory(core)
add_subdirectory(compare)
add_subdirectory(lumped)
add_subdirectory(fem)
add_subdirectory(apps/gearvib)
if(GEARVIB_HAVE_FEM)
  add_subdirectory(studies)
  add_subdirectory(apps/gearvib-fem)
endif()

# The Python module gearvib (python/): its lumped part always, its FE part with the FE model.
if(GEARVIB_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: libraries, headers, programs, the Python package and gearvibConfig.cmake.
include(cmake/GearvibInstall.cmake)

if(GEARVIB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(cmake/GearvibTesting.cmake)
  add_subdirectory(tests)
endif()

# Benchmarks are optional: without Google Benchmark (libbenchmark-dev) its programs are skipped
# with a message, and everything else builds.
if(GEARVIB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(GEARVIB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES PACKAGES_FOUND PACKAGES_NOT_FOUND)
