#!/usr/bin/env bash
# Builds gearvib and its tests with AddressSanitizer and UndefinedBehaviorSanitizer (Debug,
# assertions on) into build-asan/ and runs the whole test suite there but the FE stability suite's
# heavy cases (FeStabilityHeavy.*: 15,000-coordinate solves twice, minutes each at -O0 with ASan;
# CurvedMeshHeavy.*: four solves up to 60k coordinates, and n = 2 meshed twice (233 s under ASan);
# AttributionHeavy.*: compare on n = 2 and n = 3 with elastic counter-shafts; check.sh runs them in Release). CI runs it
# after check.sh. The Python module is left out: an ASan-built extension needs the sanitizer
# runtime preloaded into the interpreter; check.sh tests it in Release.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DGEARVIB_BUILD_BENCHMARKS=OFF -DGEARVIB_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
  >build-asan-configure.log 2>&1 || { cat build-asan-configure.log; exit 1; }
cmake --build build-asan -j"$(nproc)"
# OpenMPI's plugins stay loaded at exit, so that LeakSanitizer can name their frames (lsan.supp)
OMPI_MCA_mca_base_component_disable_dlclose=1 \
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  LSAN_OPTIONS=suppressions="$PWD/scripts/lsan.supp":print_suppressions=0 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E '^(FeStabilityHeavy|CurvedMeshHeavy|AttributionHeavy)\.'
