#!/usr/bin/env python3
"""The MPI benchmark of docs/scale.md: `mpirun -np 2 gearvib fem` against one process on the same
mesh, and whether the two give the same modes.

For each element size h it
  1. meshes the scene once with `gearvib mesh --order 2` (curved P2; the scene's [fem] keys);
  2. runs `gearvib fem --mesh --eigensolver slepc` PAIRS times each, alternated: one process
     (SLEPc + MUMPS), then `mpirun -np 2` (K, M and the Krylov vectors split over both ranks,
     MUMPS factoring and solving on both; the default under mpirun);
  3. runs the block Lanczos once on one process (on CHOLMOD: the serial default) and once on two
     ranks (on MUMPS's factor, its basis on rank 0);
  4. compares the two-rank SLEPc modes with the one-rank SLEPc ones and with the block Lanczos ones:
     the largest relative difference of the flexible frequencies, and the smallest MAC of the
     fitted shapes, reported as 1 − MAC (each two-rank mode against the span of the other run's
     modes within 1e-6 of its frequency, so that a repeated pair counts as the plane it spans).
With --weak H it also runs the serial default on a mesh of size H (about half the coordinates
of the last size, for weak scaling: one process at N against two ranks at 2N).
Wall time and peak memory of each rank come from /usr/bin/time; stage times and the assembly's
split (rows and cells per rank, cells integrated on two or more ranks) from rank 0's JSON.
It writes OUT (CSV: one row per run) and prints a Markdown table, then each size's two ranks
against the serial default (time and peak memory ratios) and the weak scaling.

usage: bench/fem_mpi.py [--scene S] [--sizes 0.02,0.007] [--modes 30] [--pairs 2] [--weak H] [--out CSV]
"""
import argparse
import csv
import json
import os
import platform
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEARVIB = os.path.join(ROOT, "build", "apps", "gearvib", "gearvib")
STAGES = {"assembly": "assembly_s", "factorization": "factorization_s", "lanczos": "eigensolve_s", "fit": "fit_and_bounds_s"}


def machine():
    """'AMD EPYC (family 26, AVX-512)' from /proc/cpuinfo, else the platform's name."""
    try:
        info = dict(line.split(":", 1) for line in open("/proc/cpuinfo").read().split("\n\n")[0].splitlines() if ":" in line)
        info = {k.strip(): v.strip() for k, v in info.items()}
        simd = "AVX-512" if "avx512f" in info.get("flags", "").split() else "AVX2" if "avx2" in info.get("flags", "").split() else "no AVX2"
        return "%s (family %s, %s)" % (info.get("model name", "?"), info.get("cpu family", "?"), simd)
    except OSError:
        return platform.machine()


def run(cmd, log, env=None):
    with open(log, "w") as out:
        p = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, env=env)
    if p.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), open(log).read()[-2000:]))


def timed(ranks, args, work, tag):
    """Runs gearvib fem ARGS on RANKS processes; returns (json, [wall s], [peak MB]) per rank."""
    js = os.path.join(work, tag + ".json")
    fem = [GEARVIB, "fem"] + args + ["-q", "--json", js]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    if ranks == 1:
        cmd = ["/usr/bin/time", "-f", "%e %M", "-o", os.path.join(work, tag + ".t0")] + fem
    else:
        inner = " ".join(["/usr/bin/time", "-f", "'%e %M'", "-o", os.path.join(work, tag + ".t$OMPI_COMM_WORLD_RANK")] +
                         ["'%s'" % a for a in fem])
        cmd = ["mpirun", "-np", str(ranks), "sh", "-c", inner]
    run(cmd, os.path.join(work, tag + ".log"), env)
    walls, peaks = [], []
    for r in range(ranks):
        wall, kb = open(os.path.join(work, "%s.t%d" % (tag, r))).read().split()[-2:]
        walls.append(float(wall))
        peaks.append(float(kb) / 1024.0)
    return json.load(open(js)), walls, peaks


def flexible(result):
    """Frequencies and fitted shapes (coordinates × modes) of the flexible modes."""
    n_rigid = result["rigid_body_modes"]
    f = np.array(result["frequencies_hz"][n_rigid:])
    x = np.array(result["fitted_shapes"][n_rigid:]).T
    return f, x


def agreement(a, b):
    """(max |Δf|/f, min subspace MAC) of run b's flexible modes against run a's."""
    fa, xa = flexible(a)
    fb, xb = flexible(b)
    n = min(len(fa), len(fb))
    df = float(np.max(np.abs(fb[:n] - fa[:n]) / fa[:n]))
    worst = 1.0
    for j in range(n):
        near = [i for i in range(len(fa)) if abs(fa[i] - fb[j]) <= 1e-6 * fb[j]] or [j]
        q, _ = np.linalg.qr(xa[:, near])
        v = xb[:, j]
        worst = min(worst, float(np.linalg.norm(q.T @ v) ** 2 / (v @ v)))
    return df, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "n2_dual_mesh.toml"))
    ap.add_argument("--sizes", default="0.02,0.007")
    ap.add_argument("--modes", type=int, default=30)
    ap.add_argument("--pairs", type=int, default=2)
    ap.add_argument("--weak", type=float, default=0.0, help="also the serial default at this element size (m)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks", "fem_mpi.csv"))
    o = ap.parse_args()
    if not os.path.exists(GEARVIB):
        sys.exit("build gearvib first (bash scripts/build.sh): " + GEARVIB + " is missing")
    rows = []
    work = tempfile.mkdtemp(prefix="gearvib-mpi-")
    for h in [float(s) for s in o.sizes.split(",")] + ([o.weak] if o.weak else []):
        mesh = os.path.join(work, "h%g.msh" % h)
        run([GEARVIB, "mesh", o.scene, "--element-size", str(h), "--order", "2", "-o", mesh], os.path.join(work, "mesh.log"))
        base = [o.scene, "--mesh", mesh, "--modes", str(o.modes)]
        results = {}
        runs = [("slepc", ranks, pair) for pair in range(1, o.pairs + 1) for ranks in (1, 2)] + [("block", 1, 1), ("block", 2, 1)]
        if h == o.weak:
            runs = [("block", 1, 1)]
        for solver, ranks, pair in runs:
            tag = "h%g_%s_np%d_%d" % (h, solver, ranks, pair)
            print("bench/fem_mpi.py: h = %g m, %s, %d rank(s), run %d" % (h, solver, ranks, pair), flush=True)
            res, walls, peaks = timed(ranks, base + ["--eigensolver", solver], work, tag)
            results[(solver, ranks, pair)] = res
            row = {"h_mm": round(1e3 * h, 3), "eigensolver": solver, "ranks": ranks, "run": pair, "coordinates": res["dofs"],
                   "factor_entries": res.get("factor_entries", ""), "wall_s": round(max(walls), 2),
                   "rank0_peak_mb": round(peaks[0]), "rank1_peak_mb": round(peaks[1]) if ranks > 1 else "",
                   "rows_per_rank": " ".join(str(x) for x in res.get("rows_per_rank", [])),
                   "cells_per_rank": " ".join(str(x) for x in res.get("cells_per_rank", [])),
                   "cells_on_two_or_more_ranks": res.get("cells_on_two_or_more_ranks", "")}
            for st in res["stages"]:
                if st["stage"] in STAGES:
                    row[STAGES[st["stage"]]] = round(st["seconds"], 2)
                if st["stage"] == "assembly":  # the highest rank 0 had reached by the end of assembly
                    row["rank0_peak_after_assembly_mb"] = round(st["peak_rss_mb"])
            rows.append(row)
        if h == o.weak:
            continue
        two = results[("slepc", 2, 1)]
        df1, mac1 = agreement(results[("slepc", 1, 1)], two)
        df2, mac2 = agreement(results[("block", 1, 1)], two)
        for row in rows:
            if row["h_mm"] == round(1e3 * h, 3) and row["eigensolver"] == "slepc" and row["ranks"] == 2 and row["run"] == 1:
                row.update({"df_vs_one_rank": "%.2g" % df1, "one_minus_mac_vs_one_rank": "%.2g" % (1 - mac1),
                            "df_vs_block": "%.2g" % df2, "one_minus_mac_vs_block": "%.2g" % (1 - mac2)})
    fields = ["h_mm", "eigensolver", "ranks", "run", "coordinates", "factor_entries", "assembly_s", "factorization_s", "eigensolve_s",
              "fit_and_bounds_s", "wall_s", "rank0_peak_after_assembly_mb", "rank0_peak_mb", "rank1_peak_mb", "df_vs_one_rank",
              "one_minus_mac_vs_one_rank", "df_vs_block", "one_minus_mac_vs_block", "rows_per_rank", "cells_per_rank",
              "cells_on_two_or_more_ranks"]
    with open(o.out, "w", newline="") as f:
        f.write("# bench/fem_mpi.py --scene %s --sizes %s --modes %d --pairs %d%s; %s, %d cores; stage seconds from rank 0's "
                "JSON, wall and peak memory per rank from /usr/bin/time\n"
                % (os.path.relpath(o.scene, ROOT), o.sizes, o.modes, o.pairs, " --weak %g" % o.weak if o.weak else "", machine(),
                   os.cpu_count()))
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    print("| h (mm) | coordinates | SLEPc, one rank (s) | SLEPc, two ranks (s) | speed-up | peak MB rank 0 / 1 (one rank) | "
          "block Lanczos, one rank / two ranks (s) | two vs one: max Δf/f, 1 − MAC | two vs block: max Δf/f, 1 − MAC |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    sizes = sorted({r["h_mm"] for r in rows if r["h_mm"] != round(1e3 * o.weak, 3)}, reverse=True)
    for h in sizes:
        pick = lambda solver, ranks: [r for r in rows if r["h_mm"] == h and r["eigensolver"] == solver and r["ranks"] == ranks]
        one, two = pick("slepc", 1), pick("slepc", 2)
        first = two[0]
        print("| %g | %d | %s | %s | %s | %d / %d (%d) | %.1f / %.1f | %s, %s | %s, %s |" % (
            h, one[0]["coordinates"], ", ".join("%.1f" % r["wall_s"] for r in one), ", ".join("%.1f" % r["wall_s"] for r in two),
            ", ".join("%.2f×" % (a["wall_s"] / b["wall_s"]) for a, b in zip(one, two)), first["rank0_peak_mb"],
            first["rank1_peak_mb"], one[0]["rank0_peak_mb"], pick("block", 1)[0]["wall_s"], pick("block", 2)[0]["wall_s"],
            first["df_vs_one_rank"], first["one_minus_mac_vs_one_rank"], first["df_vs_block"], first["one_minus_mac_vs_block"]))
    print()
    print("Against the serial default (the block Lanczos on CHOLMOD, one process), the same run:")
    for h in sizes:
        serial = [r for r in rows if r["h_mm"] == h and r["eigensolver"] == "block" and r["ranks"] == 1][0]
        for solver in ("slepc", "block"):
            two = [r for r in rows if r["h_mm"] == h and r["eigensolver"] == solver and r["ranks"] == 2][0]
            print("  h = %g mm, two ranks (%s): %.2f s against %.2f s (%.2f of it); peaks %d and %d MB against %d MB (%.2f and %.2f)" % (
                h, solver, two["wall_s"], serial["wall_s"], two["wall_s"] / serial["wall_s"], two["rank0_peak_mb"], two["rank1_peak_mb"],
                serial["rank0_peak_mb"], two["rank0_peak_mb"] / serial["rank0_peak_mb"], two["rank1_peak_mb"] / serial["rank0_peak_mb"]))
    if o.weak:
        one = [r for r in rows if r["h_mm"] == round(1e3 * o.weak, 3)][0]
        two = [r for r in rows if r["h_mm"] == sizes[-1] and r["eigensolver"] == "slepc" and r["ranks"] == 2][0]
        print("Weak scaling: one process at %d coordinates (h = %g mm) %.2f s, peak %d MB; two ranks at %d (%.2f times as many) "
              "%.2f s, peaks %d and %d MB" % (one["coordinates"], one["h_mm"], one["wall_s"], one["rank0_peak_mb"], two["coordinates"],
                                              two["coordinates"] / one["coordinates"], two["wall_s"], two["rank0_peak_mb"], two["rank1_peak_mb"]))
    print("wrote " + o.out)


if __name__ == "__main__":
    main()
