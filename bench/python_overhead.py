#!/usr/bin/env python3
"""What calling gearvib from Python costs over the C++ call: gearvib.modes(scene) on a scene
against the same C++ chain (model, dense solve, classification) timed in a C++ loop inside the
module (gearvib._lumped._time_modes). Best of several interleaved rounds of each; writes a CSV row per scene.

    PYTHONPATH=build/python python3 bench/python_overhead.py [--csv docs/benchmarks/python_overhead.csv]
"""
import argparse
import os
import pathlib
import platform
import time

import gearvib
from gearvib import _lumped

ROOT = pathlib.Path(__file__).resolve().parents[1]


def best_python(scene, repeats, rounds):
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(repeats):
            gearvib.modes(scene)
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


def best_cpp(scene, repeats, rounds):
    return min(_lumped._time_modes(scene, repeats) for _ in range(rounds))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csv", help="write the table here")
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    rows = []
    for name in ["n1_spur_pair", "n2_dual_mesh", "n3_trihelical", "n3_mixed_shafts"]:
        scene = gearvib.read_scene(str(ROOT / "scenes" / (name + ".toml")))
        n = len(gearvib.modes(scene))
        repeats = max(20, int(0.2 / max(best_cpp(scene, 5, 1), 1e-6)))
        best_cpp(scene, repeats, 1)  # warm-up
        cpp = py = float("inf")
        for _ in range(args.rounds):  # interleaved, so that a drift of the machine hits both alike
            cpp = min(cpp, best_cpp(scene, repeats, 1))
            py = min(py, best_python(scene, repeats, 1))
        rows.append((name, n, repeats, cpp, py, py / cpp - 1.0))
        print("%-16s %3d coordinates: C++ %.1f us, Python %.1f us per call: overhead %+.1f %%"
              % (name, n, 1e6 * cpp, 1e6 * py, 100 * (py / cpp - 1.0)))
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("# %s, %s, Python %s, %d cores; best of %d rounds\n"
                    % (time.strftime("%Y-%m-%d"), platform.processor() or platform.machine(), platform.python_version(),
                       os.cpu_count(), args.rounds))
            f.write("scene,coordinates,calls_per_round,cpp_seconds_per_call,python_seconds_per_call,overhead\n")
            for r in rows:
                f.write("%s,%d,%d,%.6g,%.6g,%.4f\n" % r)


if __name__ == "__main__":
    main()
