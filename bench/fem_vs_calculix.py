#!/usr/bin/env python3
"""The FE benchmark of docs/benchmarks.md: gearvib's FE model against CalculiX 2.20 on the same
meshes of a scene, and the cost of each stage against the number of coordinates.

For each element size h it
  1. meshes the scene with `gearvib mesh` twice from the same options: tet4 (.msh) for gearvib,
     tet10 with straight edges (.inp, Mesh.SecondOrderLinear) for CalculiX: the same cells;
  2. solves the free elastic bodies of that mesh with both codes (P2 / C3D10, the scene's
     [material], the lowest MODES flexible modes) and compares the frequencies;
  3. solves the whole scene (reference nodes, springs) with `gearvib fem` and records its stages.
It writes BENCH_DIR/fem_vs_calculix.csv and fem_stages.csv and prints a Markdown table.

usage: bench/fem_vs_calculix.py [--scene S] [--sizes 0.02,0.014,0.0105] [--modes 30] [--out DIR]
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEARVIB = os.path.join(ROOT, "build", "apps", "gearvib", "gearvib")


def run(cmd, cwd=None, env=None):
    """Runs cmd; returns (wall seconds, peak RSS of that child in MB, output). Stops on failure."""
    log = open(os.devnull if cwd is None else os.path.join(cwd, "run.log"), "w")
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT)
    _, status, usage = os.wait4(p.pid, 0)
    seconds = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit("failed (%d): %s" % (p.returncode, " ".join(cmd)))
    return seconds, usage.ru_maxrss / 1024.0, ""


def read_material(scene):
    text = open(scene).read()
    block = text[text.index("[material]"):]
    def value(key):
        return float(re.search(r"^\s*" + key + r"\s*=\s*([0-9.eE+-]+)", block, re.M).group(1))
    return value("youngs_modulus"), value("poisson_ratio"), value("density")


def calculix_frequencies(dat):
    """The (cycles/time) column of the first eigenvalue table of a CalculiX .dat file."""
    values, inside = [], False
    for line in open(dat):
        if "E I G E N V A L U E   O U T P U T" in line:
            inside = True
            continue
        if inside:
            parts = line.split()
            if len(parts) >= 4 and parts[0].isdigit():
                values.append(float(parts[3]))
            elif values and not parts:
                break
    return values


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "n2_dual_mesh.toml"))
    ap.add_argument("--sizes", default="0.02,0.014,0.0105")
    ap.add_argument("--modes", type=int, default=30)
    # 1: the ungraded meshes the published figures used (before [fem] corner_refinement = 0.5).
    ap.add_argument("--corner-refinement", default="1")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench_fem"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    E, nu, rho = read_material(a.scene)
    steel = os.path.join(a.out, "material.toml")
    with open(steel, "w") as f:
        f.write("[material]\nyoungs_modulus = %r\npoisson_ratio = %r\ndensity = %r\n" % (E, nu, rho))
    env = dict(os.environ, OMP_NUM_THREADS=str(os.cpu_count()), CCX_NPROC_EQUATION_SOLVER=str(os.cpu_count()))
    rows, stages = [], []
    for h in [float(x) for x in a.sizes.split(",")]:
        tag = "h%g" % h
        msh, inp = os.path.join(a.out, tag + ".msh"), os.path.join(a.out, tag + ".inp")
        run([GEARVIB, "mesh", a.scene, "-o", msh, "--element-size", str(h), "--corner-refinement", a.corner_refinement])
        run([GEARVIB, "mesh", a.scene, "-o", inp, "--element-size", str(h), "--order", "2", "--straight",
             "--corner-refinement", a.corner_refinement])
        # -- gearvib on the free bodies
        free_json = os.path.join(a.out, tag + "_free.json")
        g_seconds, g_mb, _ = run([GEARVIB, "fem", steel, "--mesh", msh, "--order", "2", "--modes", str(a.modes),
                                  "-q", "--json", free_json])
        free = json.load(open(free_json))
        n_rigid = free["rigid_body_modes"]
        g_freq = free["frequencies_hz"][n_rigid:n_rigid + a.modes]
        # -- CalculiX on the same cells (C3D10)
        groups = re.findall(r"^\*ELSET,ELSET=(\S+)", open(inp).read(), re.M)
        job = os.path.join(a.out, tag + "_ccx")
        with open(job + ".inp", "w") as f:
            f.write("*INCLUDE, INPUT=%s\n" % os.path.basename(inp))
            f.write("*MATERIAL, NAME=STEEL\n*ELASTIC\n%r, %r\n*DENSITY\n%r\n" % (E, nu, rho))
            for g in groups:
                f.write("*SOLID SECTION, ELSET=%s, MATERIAL=STEEL\n" % g)
            f.write("*STEP\n*FREQUENCY\n%d\n*END STEP\n" % (n_rigid + a.modes))
        c_seconds, c_mb, _ = run(["ccx", "-i", os.path.basename(job)], cwd=a.out, env=env)
        c_all = calculix_frequencies(job + ".dat")
        c_freq = c_all[n_rigid:n_rigid + a.modes]
        worst = max(abs(g - c) / c for g, c in zip(g_freq, c_freq))
        # -- gearvib on the whole scene
        scene_json = os.path.join(a.out, tag + "_scene.json")
        s_seconds, s_mb, _ = run([GEARVIB, "fem", a.scene, "--element-size", str(h), "--modes", str(a.modes),
                                  "--corner-refinement", a.corner_refinement, "-q", "--json", scene_json])
        scene = json.load(open(scene_json))
        for st in scene["stages"]:
            stages.append({"h_m": h, "fe_dofs": scene["fe_dofs"], "dofs": scene["dofs"], "stage": st["stage"],
                           "seconds": round(st["seconds"], 3), "peak_rss_mb": round(st["peak_rss_mb"], 1)})
        rows.append({"h_m": h, "cells": free["cells"], "fe_dofs": free["fe_dofs"], "rigid": n_rigid,
                     "gearvib_free_s": round(g_seconds, 2), "gearvib_free_mb": round(g_mb), "calculix_s": round(c_seconds, 2),
                     "calculix_mb": round(c_mb), "speedup": round(c_seconds / g_seconds, 2),
                     "max_rel_diff": "%.2e" % worst, "first_flexible_hz": round(g_freq[0], 3),
                     "scene_s": round(s_seconds, 2), "scene_dofs": scene["dofs"], "scene_status": scene["status"]})
        print("h = %g: %d FE coordinates, gearvib %.1f s, CalculiX %.1f s, max difference %.2e; scene %.1f s"
              % (h, free["fe_dofs"], g_seconds, c_seconds, worst, s_seconds), flush=True)
    with open(os.path.join(a.out, "fem_vs_calculix.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "fem_stages.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(stages[0].keys()))
        w.writeheader()
        w.writerows(stages)
    keys = list(rows[0].keys())
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r[k]) for k in keys) + " |")


if __name__ == "__main__":
    main()
