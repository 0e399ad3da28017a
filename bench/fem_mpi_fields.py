#!/usr/bin/env python3
"""The mode fields under mpirun (docs/scale.md): `mpirun -np 2 gearvib fem --vtu FILE.vtu`, whose
rank 0 gathers the modes and writes the whole mesh, against `--vtu FILE.pvtu`, where each rank
writes its own piece from the modes it keeps, and against the same two-rank run without fields.

It meshes the scene once at element size H (`gearvib mesh --order 2`) and runs the three PAIRS
times, alternated, with `--eigensolver slepc` and --modes MODES. Wall time and peak memory of each
rank come from /usr/bin/time, the stage times from rank 0's JSON; the bytes written are the sum
of the files' sizes; `coordinates` is the FE coordinates, tied ones included (the JSON's
fe_dofs). It writes OUT (CSV: one row per run) and prints a Markdown table.

usage: bench/fem_mpi_fields.py [--scene S] [--size 0.007] [--modes 30] [--pairs 2] [--out CSV]
"""
import argparse
import csv
import glob
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fem_mpi import GEARVIB, ROOT, machine, run, timed  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "n2_dual_mesh.toml"))
    ap.add_argument("--size", type=float, default=0.007)
    ap.add_argument("--modes", type=int, default=30)
    ap.add_argument("--pairs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks", "fem_mpi_fields.csv"))
    o = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as work:
        mesh = os.path.join(work, "mesh.msh")
        run([GEARVIB, "mesh", o.scene, "--element-size", str(o.size), "--order", "2", "-o", mesh], os.path.join(work, "mesh.log"))
        for p in range(o.pairs):
            for output in ("none", "vtu", "pvtu"):
                tag = "%s_%d" % (output, p)
                files = os.path.join(work, tag)
                args = [o.scene, "--mesh", mesh, "--eigensolver", "slepc", "--modes", str(o.modes)]
                if output != "none":
                    args += ["--vtu", files + "." + output]
                res, walls, peaks = timed(2, args, work, tag)
                written = sum(os.path.getsize(f) for f in glob.glob(files + "*vtu"))
                row = {"output": output, "run": p + 1, "coordinates": res["fe_dofs"], "modes": len(res["frequencies_hz"]),
                       "wall_s": max(walls), "rank0_peak_mb": round(peaks[0]), "rank1_peak_mb": round(peaks[1]),
                       "files": len(glob.glob(files + "*vtu")), "mb_written": round(written / 1e6, 1)}
                for st in res["stages"]:
                    if st["stage"] == "fit":
                        row["fit_and_bounds_s"] = round(st["seconds"], 2)
                rows.append(row)
                print(row, flush=True)
    os.makedirs(os.path.dirname(o.out), exist_ok=True)
    keys = ["output", "run", "coordinates", "modes", "wall_s", "fit_and_bounds_s", "rank0_peak_mb", "rank1_peak_mb", "files", "mb_written"]
    with open(o.out, "w", newline="") as f:
        f.write("# bench/fem_mpi_fields.py --scene %s --size %g --modes %d --pairs %d; %s, %d cores; wall and peak per rank "
                "from /usr/bin/time\n" % (os.path.relpath(o.scene, ROOT), o.size, o.modes, o.pairs, machine(), os.cpu_count()))
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    print("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r.get(k, "")) for k in keys) + " |")


if __name__ == "__main__":
    main()
