#!/usr/bin/env bash
# Quick start: installs what is missing, builds, and runs `gearvib modes` on the n = 3 example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
build/apps/gearvib/gearvib modes scenes/n3_trihelical.toml --json out/n3_modes.json --csv out/n3_modes.csv
echo "quickstart: wrote out/n3_modes.json and out/n3_modes.csv"
