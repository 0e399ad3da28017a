#!/usr/bin/env bash
# The layout map's cost against the number of layouts and against n, with rank-one mode updates
# and with dense solves, on the default build and on a -DGEARVIB_VECTORIZE=ON build of the same
# tree, in one run on one machine (build/bench/map_scaling prints the CPU first). The vectorised
# build goes to build-vectorised/ (only its lumped library and map_scaling are built).
#
#   bench/map_scaling.sh            # prints CSV: build, then map_scaling's columns
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -x build/bench/map_scaling ]] || { echo "map_scaling.sh: build/bench/map_scaling missing: run scripts/build.sh" >&2; exit 2; }
if [[ ! -x build-vectorised/bench/map_scaling ]] || [[ build-vectorised/bench/map_scaling -ot build/bench/map_scaling ]]; then
  mkdir -p build-vectorised
  cmake -S . -B build-vectorised -DCMAKE_BUILD_TYPE=Release -DGEARVIB_VECTORIZE=ON -DGEARVIB_BUILD_TESTS=OFF \
    >build-vectorised/configure.log 2>&1 || { tail -20 build-vectorised/configure.log; exit 1; }
  cmake --build build-vectorised -j"$(nproc)" --target map_scaling >build-vectorised/build.log 2>&1 ||
    { tail -40 build-vectorised/build.log; exit 1; }
fi
for b in build build-vectorised; do
  "$b/bench/map_scaling" scenes/n3_trihelical.toml | sed -e "/^#/!s/^/$b,/" -e "s/^study,/build,study,/"
done
