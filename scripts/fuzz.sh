#!/usr/bin/env bash
# Fuzzes a reader with libFuzzer under AddressSanitizer and UndefinedBehaviorSanitizer, for a
# bounded time. Usage: scripts/fuzz.sh scene|msh [SECONDS=120].
#   scene: the scene reader (and, for scenes it accepts, assembly and the modal solve); crashers
#          land in tests/lumped/fuzz_regressions/ (replayed by tests/lumped/fuzz_regression_test.cpp).
#   msh:   the Gmsh mesh reader (and, for meshes it accepts, check_mesh, statistics and connected
#          pieces); crashers land in tests/fem/msh_regressions/ (replayed by tests/fem/mesh_file_test.cpp).
# Commit the crashers: the test suite then replays them.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:?usage: scripts/fuzz.sh scene|msh [SECONDS]}"
seconds="${2:-120}"
case "$target" in
  scene) regressions=tests/lumped/fuzz_regressions; seeds=(scenes/*.toml) ;;
  msh) regressions=tests/fem/msh_regressions; seeds=() ;;
  *) echo "scripts/fuzz.sh: unknown target '$target': scene or msh" >&2; exit 2 ;;
esac
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DGEARVIB_BUILD_FUZZERS=ON -DGEARVIB_BUILD_TESTS=OFF -DGEARVIB_BUILD_BENCHMARKS=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_deal.II=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  >build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
cmake --build build-fuzz -j"$(nproc)" --target "${target}_fuzzer"
corpus="build-fuzz/corpus-$target"
mkdir -p "$corpus"
cp "${seeds[@]}" "$regressions"/* "$corpus"/ 2>/dev/null || true
"build-fuzz/fuzz/${target}_fuzzer" "$corpus" -max_total_time="$seconds" -max_len=8192 -timeout=5 \
  -artifact_prefix="$regressions/" -print_final_stats=1
