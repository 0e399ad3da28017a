#!/usr/bin/env bash
# Kept for old notes: the scene fuzzer, as scripts/fuzz.sh scene [SECONDS].
exec "$(dirname "$0")/fuzz.sh" scene "$@"
