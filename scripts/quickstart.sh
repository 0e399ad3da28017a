#!/usr/bin/env bash
# Quick start: installs what is missing, builds, runs `gearvib modes` on the n = 3 example and
# the FE model (`gearvib fem`) on the n = 1 example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
build/apps/gearvib/gearvib modes scenes/n3_trihelical.toml --json out/n3_modes.json --csv out/n3_modes.csv
build/apps/gearvib/gearvib fem scenes/n1_spur_pair.toml --json out/n1_fem.json --vtu out/n1_fem.vtu -q
echo "quickstart: wrote out/n3_modes.json, out/n3_modes.csv, out/n1_fem.json and out/n1_fem.vtu"
