#!/usr/bin/env python3
"""Compares two JSON files key for key, timings aside (scripts/same-outputs.sh).

Keys that hold wall time or memory (`seconds`, `*_seconds`, `peak_rss_mb`, `peak_rss_mb_per_rank`, `*_peak_mb`, ...)
are not compared. A list of timed stages (objects with `stage` and `seconds`) is compared as
the set of its stage names: a change may run the same stages in another order. Numbers must
agree to --tolerance relative (0: exactly); strings, booleans, nulls and key sets exactly.
Prints one line per difference (at most 40) and a summary; exit 0 when equal, 1 otherwise.
"""
import argparse
import json
import math
import re
import sys

TIMING = re.compile(r"(^|_)(seconds|peak_rss_mb|peak_rss_mb_per_rank|peak_mb|wall_s|time_s)$")


def is_stage_list(v):
    return isinstance(v, list) and v and all(isinstance(e, dict) and "stage" in e and "seconds" in e for e in v)


def compare(a, b, path, tol, out, worst):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if TIMING.search(k):
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in the {'candidate' if k not in a else 'reference'}")
                continue
            compare(a[k], b[k], f"{path}/{k}", tol, out, worst)
    elif is_stage_list(a) and is_stage_list(b):
        sa, sb = sorted(e["stage"] for e in a), sorted(e["stage"] for e in b)
        if sa != sb:
            out.append(f"{path}: stages {sa} against {sb}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries against {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            compare(x, y, f"{path}[{i}]", tol, out, worst)
    elif isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        if a != b:
            out.append(f"{path}: {json.dumps(a)[:120]} against {json.dumps(b)[:120]}")
    else:
        if a == b:
            return
        if math.isnan(a) and math.isnan(b):
            return
        d = abs(a - b) / max(abs(a), abs(b), 1e-300)
        worst[0] = max(worst[0], d)
        if d > tol:
            out.append(f"{path}: {a!r} against {b!r} (relative {d:.2e})")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("reference")
    p.add_argument("candidate")
    p.add_argument("--tolerance", type=float, default=0.0)
    p.add_argument("--label", default="")
    args = p.parse_args()
    with open(args.reference) as f:
        a = json.load(f)
    with open(args.candidate) as f:
        b = json.load(f)
    out, worst = [], [0.0]
    compare(a, b, "", args.tolerance, out, worst)
    label = args.label or args.candidate
    for line in out[:40]:
        print(f"  {label}: {line}")
    if len(out) > 40:
        print(f"  {label}: ... {len(out) - 40} more")
    verdict = "same" if not out else f"{len(out)} differences"
    print(f"{label}: {verdict} (largest relative difference of a number {worst[0]:.2e})")
    return 0 if not out else 1


if __name__ == "__main__":
    sys.exit(main())
