#!/usr/bin/env bash
# Times the default build against a reference build of another commit, side by side, on the
# same machine in one run: the FE solve of n = 2 (gearvib fem), its comparison (gearvib compare)
# and the paper's 1-degree layout map on n = 3 (gearvib sweep, 130,321 layouts). Each command runs
# RUNS times (default 2), reference and candidate alternating; prints one CSV line per run.
#
#   bench/side_by_side.sh REFERENCE_BUILD [CANDIDATE_BUILD]     (CANDIDATE_BUILD defaults to build)
#
# scripts/same-outputs.sh REV builds a reference into build-reference/SHA.
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:?usage: bench/side_by_side.sh REFERENCE_BUILD [CANDIDATE_BUILD]}
new=${2:-build}
runs=${RUNS:-2}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
map=(sweep scenes/n3_trihelical.toml --set "mesh[2].position_angle=0:360:1" --set "mesh[3].position_angle=0:360:1"
     --measure peak_force:1 --measure peak_force:2 --measure peak_force:3 --measure power:1 --measure power:2
     --measure power:3 --unit-error --harmonics 1 --band 1000:3000 --band-step 2 -q)
echo "command,build,run,wall_s"
for run in $(seq 1 "$runs"); do
  for side in reference candidate; do
    bin=$([[ $side == reference ]] && echo "$ref" || echo "$new")/apps/gearvib/gearvib
    for name in fem_n2 compare_n2 map_n3; do
      case $name in
        fem_n2) cmd=(fem scenes/n2_dual_mesh.toml -q --json "$out/fem.json") ;;
        compare_n2) cmd=(compare scenes/n2_dual_mesh.toml -q) ;;
        map_n3) cmd=("${map[@]}") ;;
      esac
      t0=$EPOCHREALTIME
      "$bin" "${cmd[@]}" >/dev/null 2>&1 || [[ $? -eq 1 ]]
      t1=$EPOCHREALTIME
      echo "$name,$side,$run,$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')"
    done
  done
done
