#!/usr/bin/env bash
# The quick start, then the whole test suite, then the installed package (check-install.sh). This is what CI runs (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/quickstart.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
bash scripts/check-install.sh
