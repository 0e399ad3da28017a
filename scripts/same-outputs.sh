#!/usr/bin/env bash
# Shows that a change keeps the examples' outputs: runs `gearvib fem --json` and
# `gearvib compare --json` on every scene in scenes/ with this tree's build (build/) and with a
# reference build of REV, and compares the JSON key for key (scripts/same_json.py; timings,
# memory peaks and the order of the timed stages aside).
#
#   scripts/same-outputs.sh [REV]        REV defaults to origin/main, else main
#   REFERENCE_BUILD=DIR scripts/same-outputs.sh   reuse a reference build (DIR/apps/gearvib/gearvib and gearvib-fem)
#   TOLERANCE=1e-12 ...                  largest relative difference of a number (default 0: exact)
#
# The reference is built once per commit into build-reference/REV_SHA (Release, without tests,
# benchmarks and the Python module), outside what git tracks. Exit 0 when every file is the
# same, 1 otherwise, 2 on bad use.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
rev=${1:-}
if [[ -z "$rev" ]]; then
  if git rev-parse --verify -q origin/main >/dev/null; then rev=origin/main; else rev=main; fi
fi
if [[ -z "${REFERENCE_BUILD:-}" ]]; then
  sha=$(git rev-parse --verify -q "$rev^{commit}") || { echo "same-outputs: no commit '$rev'" >&2; exit 2; }
  REFERENCE_BUILD=$root/build-reference/$sha
  if [[ ! -x "$REFERENCE_BUILD/apps/gearvib/gearvib-fem" ]]; then
    src=$root/build-reference/src-$sha
    rm -rf "$src"
    mkdir -p "$src"
    git archive "$sha" | tar -x -C "$src"
    echo "same-outputs: building $rev ($sha) into $REFERENCE_BUILD" >&2
    cmake -S "$src" -B "$REFERENCE_BUILD" -DCMAKE_BUILD_TYPE=Release -DGEARVIB_REQUIRE_FEM=ON -DGEARVIB_BUILD_TESTS=OFF \
      -DGEARVIB_BUILD_BENCHMARKS=OFF -DGEARVIB_BUILD_PYTHON=OFF >"$REFERENCE_BUILD.configure.log" 2>&1 ||
      { cat "$REFERENCE_BUILD.configure.log"; exit 1; }
    cmake --build "$REFERENCE_BUILD" -j"$(nproc)" --target gearvib gearvib-fem >"$REFERENCE_BUILD.build.log" 2>&1 ||
      { tail -40 "$REFERENCE_BUILD.build.log"; exit 1; }
  fi
fi
[[ -x build/apps/gearvib/gearvib-fem ]] || { echo "same-outputs: build/ has no gearvib-fem: run scripts/build.sh" >&2; exit 2; }

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
for scene in scenes/*.toml; do
  name=$(basename "$scene" .toml)
  for side in reference candidate; do
    bin=$([[ $side == reference ]] && echo "$REFERENCE_BUILD" || echo "$root/build")
    # exit 1 is a FAIL verdict of compare or an inaccurate fem solve: the JSON is still written
    "$bin/apps/gearvib/gearvib" fem "$scene" --json "$out/$side-fem-$name.json" >/dev/null 2>&1 || [[ $? -eq 1 ]]
    "$bin/apps/gearvib/gearvib" compare "$scene" -q --json "$out/$side-compare-$name.json" >/dev/null 2>&1 || [[ $? -eq 1 ]]
  done
  for kind in fem compare; do
    python3 scripts/same_json.py --tolerance "${TOLERANCE:-0}" "$out/reference-$kind-$name.json" "$out/candidate-$kind-$name.json" \
      --label "$kind $name" || status=1
  done
done
[[ $status -eq 0 ]] && echo "same-outputs: every fem and compare JSON of scenes/ equals $rev's (timings aside)" ||
  echo "same-outputs: some outputs differ from $rev's" >&2
exit $status
