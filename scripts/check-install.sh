#!/usr/bin/env bash
# The installed package, as another project uses it: `cmake --install build` into a fresh prefix;
# the consumer project examples/verification (find_package(gearvib), a GoogleTest
# model-verification test) configured, built and run against that prefix; the installed programs;
# and the Python module imported from the prefix. check.sh runs it after the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=$(mktemp -d "${TMPDIR:-/tmp}/gearvib-install.XXXXXX")
trap 'rm -rf "$prefix"' EXIT
cmake --install build --prefix "$prefix" >"$prefix/install.log" || { cat "$prefix/install.log"; exit 1; }
echo "check-install: installed into $prefix"

if [ ! -f "$prefix/lib/cmake/gearvib/gearvibTargets.cmake" ] || ! grep -q "gearvib::studies" "$prefix/lib/cmake/gearvib/gearvibTargets.cmake"; then
  echo "check-install: this build has no FE model, so the consumer project (it links gearvib::studies) is skipped"
  skip_consumer=1
fi
if [ -z "${skip_consumer:-}" ]; then
cmake -S examples/verification -B "$prefix/build-verification" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >"$prefix/configure.log" 2>&1 || { cat "$prefix/configure.log"; exit 1; }
cmake --build "$prefix/build-verification" -j"$(nproc)"
ctest --test-dir "$prefix/build-verification" --output-on-failure
fi

"$prefix/bin/gearvib" modes scenes/n3_trihelical.toml -q
[ -n "${skip_consumer:-}" ] || "$prefix/bin/gearvib" fem scenes/n1_spur_pair.toml --order 1 -q

cache_value() { sed -n "s/^$1:[A-Z]*=//p" build/CMakeCache.txt; }
python=$(cache_value GEARVIB_PYTHON_EXECUTABLE_USED)
if [ -n "$python" ]; then
  PYTHONPATH="$prefix/$(cache_value GEARVIB_PYTHON_INSTALL_DIR)" "$python" - "$prefix" <<'PY'
import sys
import gearvib
assert gearvib.__file__.startswith(sys.argv[1]), gearvib.__file__
f = gearvib.modes(gearvib.read_scene("scenes/n3_trihelical.toml")).frequencies_hz[5]
print("check-install: gearvib from", gearvib.__file__, "f6 =", f)
assert abs(f - 83.75) < 0.01, f
PY
fi
echo "check-install: passed"
