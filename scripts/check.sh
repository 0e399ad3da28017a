#!/usr/bin/env bash
# The quick start, then the whole test suite. This is what CI runs (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/quickstart.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
