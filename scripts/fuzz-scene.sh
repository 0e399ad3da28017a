#!/usr/bin/env bash
# Fuzzes the scene reader (and, for scenes it accepts, assembly and the modal solve) with
# libFuzzer under AddressSanitizer and UndefinedBehaviorSanitizer, for a bounded time.
# Usage: scripts/fuzz-scene.sh [SECONDS=120]. Crashers land in tests/lumped/fuzz_regressions/,
# which the test suite replays (tests/lumped/fuzz_regression_test.cpp): commit them.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-120}"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DGEARVIB_BUILD_FUZZERS=ON -DGEARVIB_BUILD_TESTS=OFF -DGEARVIB_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  >build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
cmake --build build-fuzz -j"$(nproc)" --target scene_fuzzer
corpus=build-fuzz/corpus
mkdir -p "$corpus"
cp scenes/*.toml tests/lumped/fuzz_regressions/* "$corpus"/ 2>/dev/null || true
build-fuzz/fuzz/scene_fuzzer "$corpus" -max_total_time="$seconds" -max_len=8192 -timeout=5 \
  -artifact_prefix=tests/lumped/fuzz_regressions/ -print_final_stats=1
