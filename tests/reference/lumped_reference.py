#!/usr/bin/env python3
"""A second, independent implementation of the lumped model (pure Python, no numpy), written
from the paper's equations and the conventions of docs/model.md rather than from gearvib's code:

- the mesh row from the paper's eq. (3b-c) term by term (gearvib builds it geometrically),
- the explicit 12 x 8 matrix T_s,i of eq. (8) and dense products T^T K T, T^T M T,
- Przemieniecki's Timoshenko matrix typed out entry by entry,
- eigenvalues by cyclic Jacobi rotations (gearvib: Householder tridiagonalisation + QR).

It generates random scenes (n = 1..3, spur and helical, cw and ccw, any beta, both shaft
models, bearings with zeros and tilt springs), runs `gearvib modes --json` on each and checks
the dimension, the rigid-body count and every flexible frequency to 1e-8 relative; on the
first 8 scenes also `gearvib response` (unit errors on every mesh, excitation axis, zeta 0.03)
against a direct complex solve with C = M Q diag(2 zeta w_r) Q^T M: every mesh force at four
frequencies to 1e-8.

Usage: lumped_reference.py GEARVIB_EXECUTABLE [N_SCENES] [SEED]
"""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

RTOL = 1e-8


def zeros(n, m):
    return [[0.0] * m for _ in range(n)]


def eq3_row(phi, psi, beta, gamma, rp, rg):
    """delta = tau_g - tau_p over {u_p (6), u_g (6)}, eq. (1) and (3)."""
    phit = math.atan(math.tan(phi) / math.cos(psi))
    psit = math.asin(math.cos(phi) * math.sin(psi))
    alpha = math.pi + beta + phit if gamma > 0 else beta - phit
    s, c = math.sin(psit), math.cos(psit)
    tau_p = [gamma * s, -math.sin(alpha) * c, math.cos(alpha) * c,
             -gamma * rp * math.cos(phit) * c, gamma * rp * math.sin(beta) * s,
             -gamma * rp * math.cos(beta) * s]
    tau_g = [gamma * s, -math.sin(alpha) * c, math.cos(alpha) * c,
             gamma * rg * math.cos(phit) * c, -gamma * rg * math.sin(beta) * s,
             gamma * rg * math.cos(beta) * s]
    return [-v for v in tau_p] + tau_g


def timoshenko(E, nu, ro, ri, L):
    G = E / (2 * (1 + nu))
    A = math.pi * (ro ** 2 - ri ** 2)
    I = math.pi * (ro ** 4 - ri ** 4) / 4
    J = 2 * I
    m = ri / ro
    kappa = 6 * (1 + nu) * (1 + m * m) ** 2 / ((7 + 6 * nu) * (1 + m * m) ** 2 + (20 + 12 * nu) * m * m)
    Phi = 12 * E * I / (kappa * G * A * L * L)
    a, t, b = E * A / L, G * J / L, E * I / ((1 + Phi) * L ** 3)
    k = zeros(12, 12)
    k[0][0] = k[6][6] = a; k[0][6] = k[6][0] = -a
    k[3][3] = k[9][9] = t; k[3][9] = k[9][3] = -t
    # x-y plane (u_y = 1, 7; theta_z = 5, 11)
    e = {(1, 1): 12, (1, 5): 6 * L, (1, 7): -12, (1, 11): 6 * L,
         (5, 5): (4 + Phi) * L * L, (5, 7): -6 * L, (5, 11): (2 - Phi) * L * L,
         (7, 7): 12, (7, 11): -6 * L, (11, 11): (4 + Phi) * L * L,
         # x-z plane (u_z = 2, 8; theta_y = 4, 10)
         (2, 2): 12, (2, 4): -6 * L, (2, 8): -12, (2, 10): -6 * L,
         (4, 4): (4 + Phi) * L * L, (4, 8): 6 * L, (4, 10): (2 - Phi) * L * L,
         (8, 8): 12, (8, 10): 6 * L, (10, 10): (4 + Phi) * L * L}
    for (i, j), v in e.items():
        k[i][j] = k[j][i] = b * v
    return k, A


def jacobi_eigenvalues(a):
    return jacobi(a)[0]


def jacobi(a):
    """Eigenvalues (ascending) and eigenvectors (columns) of a symmetric matrix."""
    n = len(a)
    a = [row[:] for row in a]
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for sweep in range(100):
        off = sum(a[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        diag = sum(a[i][i] ** 2 for i in range(n))
        if off <= 1e-36 * diag:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if a[p][q] == 0.0:
                    continue
                theta = (a[q][q] - a[p][p]) / (2 * a[p][q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1))
                c = 1 / math.sqrt(t * t + 1)
                s = t * c
                for k in range(n):
                    akp, akq = a[k][p], a[k][q]
                    a[k][p], a[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = a[p][k], a[q][k]
                    a[p][k], a[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = v[k][p], v[k][q]
                    v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    order = sorted(range(n), key=lambda i: a[i][i])
    return [a[i][i] for i in order], [[v[k][i] for i in order] for k in range(n)]


def model(scene, want_all=False):
    """Full M (diagonal, as a list), K and T of docs/model.md; returns (K_red, M_red)."""
    mat = scene["material"]
    n = len(scene["mesh"])
    shafts = scene.get("countershaft", [])
    # Full layout: engine, then per mesh pinion, gear (+ inner nodes after gear i), load.
    idx, nfull = {}, 1
    for i in range(n):
        idx[("p", i)] = nfull; nfull += 6
        idx[("g", i)] = nfull; nfull += 6
        if i < n - 1 and shafts[i]["model"] == "timoshenko":
            for k in range(1, shafts[i].get("elements", 1)):
                idx[("s", i, k)] = nfull; nfull += 6
    load = nfull; nfull += 1
    M = [0.0] * nfull
    K = zeros(nfull, nfull)

    def disc(body, shaft_r):
        rho = body.get("material", mat)["density"]
        ro = body.get("outer_radius", body["pitch_radius"])
        ri = body.get("bore_radius", shaft_r)
        m = body.get("mass", rho * math.pi * (ro * ro - ri * ri) * body["face_width"])
        if "inertia" in body:
            return m, body["inertia"]
        ix = m * (ro * ro + ri * ri) / 2
        it = m * (3 * (ro * ro + ri * ri) + body["face_width"] ** 2) / 12
        return m, [ix, it, it]

    masses = {}
    for i in range(n):
        for side, key in (("p", "pinion"), ("g", "gear")):
            b = scene["mesh"][i][key]
            on_shaft = (side == "p" and i > 0) or (side == "g" and i < n - 1)
            shaft = shafts[i - 1 if side == "p" else i] if on_shaft else None
            m, inertia = disc(b, shaft["diameter"] / 2 if shaft else 0.0)
            masses[(side, i)] = m
            o = idx[(side, i)]
            for c, v in enumerate([m, m, m] + list(inertia)):
                M[o + c] += v
            br = b.get("bearing", {})
            tilt = br.get("tilt", [0.0, 0.0])
            for c, v in enumerate([br.get("x", 0.0), br.get("y", 0.0), br.get("z", 0.0), 0.0, tilt[0], tilt[1]]):
                K[o + c][o + c] += v
    # Meshes, eq. (3).
    mesh_rows = []
    for i, mesh in enumerate(scene["mesh"]):
        gamma = 1 if mesh["rotation"] == "cw" else -1
        w = eq3_row(math.radians(mesh["pressure_angle"]), math.radians(mesh.get("helix_angle", 0.0)),
                    math.radians(mesh.get("position_angle", 0.0)), gamma,
                    mesh["pinion"]["pitch_radius"], mesh["gear"]["pitch_radius"])
        dofs = [idx[("p", i)] + c for c in range(6)] + [idx[("g", i)] + c for c in range(6)]
        mesh_rows.append((dofs, w, mesh["stiffness"]))
        for a in range(12):
            for b in range(12):
                K[dofs[a]][dofs[b]] += mesh["stiffness"] * w[a] * w[b]
    # Engine and load.
    for r, other in ((0, idx[("p", 0)] + 3), (load, idx[("g", n - 1)] + 3)):
        rot = scene["engine"] if r == 0 else scene["load"]
        M[r] += rot["inertia"]
        k = rot["torsional_stiffness"]
        K[r][r] += k; K[other][other] += k; K[r][other] -= k; K[other][r] -= k
    # Counter-shafts.
    lever = {}
    for i, s in enumerate(shafts):
        sm = s.get("material", mat)
        ro, ri = s["diameter"] / 2, s.get("bore_diameter", 0.0) / 2
        k_el = s.get("elements", 1) if s["model"] == "timoshenko" else 1
        nodes = [idx[("g", i)]] + [idx[("s", i, k)] for k in range(1, k_el)] + [idx[("p", i + 1)]]
        le = s["length"] / k_el
        A = math.pi * (ro * ro - ri * ri)
        half = sm["density"] * A * le / 2
        r2 = ro * ro + ri * ri
        mh = [half, half, half, half * r2 / 2, half * (3 * r2 + le * le / 4) / 12, half * (3 * r2 + le * le / 4) / 12]
        for e in range(k_el):
            for node in (nodes[e], nodes[e + 1]):
                for c in range(6):
                    M[node + c] += mh[c]
            if s["model"] == "timoshenko":
                ke, _ = timoshenko(sm["youngs_modulus"], sm["poisson_ratio"], ro, ri, le)
            else:
                ke = zeros(12, 12)
                G = sm["youngs_modulus"] / (2 * (1 + sm["poisson_ratio"]))
                a = sm["youngs_modulus"] * A / s["length"]
                t = G * math.pi * (ro ** 4 - ri ** 4) / 2 / s["length"]
                ke[0][0] = ke[6][6] = a; ke[0][6] = ke[6][0] = -a
                ke[3][3] = ke[9][9] = t; ke[3][9] = ke[9][3] = -t
            dofs = [nodes[e] + c for c in range(6)] + [nodes[e + 1] + c for c in range(6)]
            for a_ in range(12):
                for b_ in range(12):
                    K[dofs[a_]][dofs[b_]] += ke[a_][b_]
        if s["model"] == "rigid":
            m1 = masses[("g", i)] + sm["density"] * A * s["length"] / 2
            m2 = masses[("p", i + 1)] + sm["density"] * A * s["length"] / 2
            lever[i] = (s["length"] * m2 / (m1 + m2), s["length"] * m1 / (m1 + m2))
    # T: identity except the rigid shafts' T_s,i (eq. 8, 1-based entries as printed).
    cols, col_of = [], {}
    reduced = 0
    T_entries = []  # (full row, reduced col, value)
    f = 0
    while f < nfull:
        rigid_here = None
        for i in lever:
            if idx[("g", i)] == f:
                rigid_here = i
        if rigid_here is None:
            T_entries.append((f, reduced, 1.0)); reduced += 1; f += 1
            continue
        lsa, lsb = lever[rigid_here]
        Ts = {(1, 1): 1, (2, 3): 1, (2, 6): -lsa, (3, 4): 1, (3, 5): lsa, (4, 2): 1, (5, 5): 1,
              (6, 6): 1, (7, 7): 1, (8, 3): 1, (8, 6): lsb, (9, 4): 1, (9, 5): -lsb, (10, 8): 1,
              (11, 5): 1, (12, 6): 1}
        for (r, c), v in Ts.items():
            T_entries.append((f + r - 1, reduced + c - 1, v))
        f += 12; reduced += 8
    T = zeros(nfull, reduced)
    for r, c, v in T_entries:
        T[r][c] += v
    KT = [[sum(K[r][k] * T[k][c] for k in range(nfull) if T[k][c]) for c in range(reduced)] for r in range(nfull)]
    Kr = [[sum(T[k][r] * KT[k][c] for k in range(nfull) if T[k][r]) for c in range(reduced)] for r in range(reduced)]
    Mr = [[sum(T[k][r] * M[k] * T[k][c] for k in range(nfull)) for c in range(reduced)] for r in range(reduced)]
    if want_all:
        # Each mesh row on the solved coordinates: w_i T.
        rows = [([sum(w[a] * T[dofs[a]][c] for a in range(12)) for c in range(reduced)], k) for dofs, w, k in mesh_rows]
        return Kr, Mr, rows
    return Kr, Mr


def frequencies(scene):
    Kr, Mr = model(scene)
    n = len(Kr)
    for i in range(n):
        for j in range(n):
            if i != j:
                assert abs(Mr[i][j]) <= 1e-12 * math.sqrt(Mr[i][i] * Mr[j][j]), "T^T M T not diagonal"
    d = [1 / math.sqrt(Mr[i][i]) for i in range(n)]
    A = [[d[i] * Kr[i][j] * d[j] for j in range(n)] for i in range(n)]
    lam = jacobi_eigenvalues(A)
    top = max(abs(v) for v in lam)
    return n, [0.0 if v <= 1e-11 * top else math.sqrt(v) / (2 * math.pi) for v in lam]


def complex_solve(A, b):
    """Gaussian elimination with partial pivoting, complex."""
    n = len(A)
    A = [row[:] + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c]))
        A[c], A[p] = A[p], A[c]
        for r in range(c + 1, n):
            f = A[r][c] / A[c][c]
            if f != 0:
                for k in range(c, n + 1):
                    A[r][k] -= f * A[c][k]
    x = [0j] * n
    for r in range(n - 1, -1, -1):
        x[r] = (A[r][n] - sum(A[r][k] * x[k] for k in range(r + 1, n))) / A[r][r]
    return x


def mesh_forces(scene, zeta, freqs_hz):
    """|F_m,i| for unit errors e_j = 1 m on every mesh at the same frequency (added coherently),
    by direct solution of (K - w^2 M + i w C) U = F, C = M Q diag(2 zeta w_r) Q^T M."""
    Kr, Mr, rows = model(scene, want_all=True)
    n = len(Kr)
    m = [Mr[i][i] for i in range(n)]
    d = [1 / math.sqrt(v) for v in m]
    lam, V = jacobi([[d[i] * Kr[i][j] * d[j] for j in range(n)] for i in range(n)])
    top = max(abs(v) for v in lam)
    Q = [[d[i] * V[i][r] for r in range(n)] for i in range(n)]
    damp = [0.0 if lam[r] <= 1e-11 * top else 2 * zeta * math.sqrt(lam[r]) for r in range(n)]
    MQ = [[m[i] * Q[i][r] for r in range(n)] for i in range(n)]
    C = [[sum(MQ[i][r] * damp[r] * MQ[j][r] for r in range(n)) for j in range(n)] for i in range(n)]
    F = [sum(-k * w[c] for w, k in rows) for c in range(n)]  # e_j = 1 on every mesh
    out = []
    for f in freqs_hz:
        w = 2 * math.pi * f
        A = [[Kr[i][j] - w * w * (m[i] if i == j else 0.0) + 1j * w * C[i][j] for j in range(n)] for i in range(n)]
        u = complex_solve(A, [complex(v) for v in F])
        out.append([abs(k * (sum(wr[c] * u[c] for c in range(n)) + 1.0)) for wr, k in rows])
    return out


def random_scene(rng):
    n = rng.randint(1, 3)
    def body(r, shaft_d):
        b = {"teeth": rng.randint(15, 80), "pitch_radius": r, "face_width": rng.uniform(0.01, 0.04)}
        if rng.random() < 0.3:
            b["bore_radius"] = rng.uniform(0.0, 0.5 * r)
        elif shaft_d and shaft_d / 2 >= r:
            b["bore_radius"] = 0.3 * r
        if rng.random() < 0.2:
            b["mass"] = rng.uniform(0.5, 5.0)
        if rng.random() < 0.2:
            b["inertia"] = [rng.uniform(1e-3, 1e-2), rng.uniform(5e-4, 5e-3), rng.uniform(5e-4, 5e-3)]
            b["mass"] = b.get("mass", 2.0)
        br = {}
        for k in "xyz":
            if rng.random() < 0.8:
                br[k] = rng.choice([0.0, 10 ** rng.uniform(8, 9)])
        if rng.random() < 0.3:
            br["tilt"] = [rng.uniform(0, 1e6), rng.uniform(0, 1e6)]
        b["bearing"] = br
        return b
    shafts = [{"length": rng.uniform(0.08, 0.3), "diameter": rng.uniform(0.03, 0.07),
               "model": rng.choice(["timoshenko", "rigid"])} for _ in range(n - 1)]
    for s in shafts:
        if s["model"] == "timoshenko" and rng.random() < 0.5:
            s["elements"] = rng.randint(2, 4)
        if rng.random() < 0.3:
            s["bore_diameter"] = 0.4 * s["diameter"]
    meshes = []
    rotation = rng.choice(["cw", "ccw"])
    for i in range(n):
        rp, rg = rng.uniform(0.03, 0.08), rng.uniform(0.03, 0.12)
        meshes.append({"rotation": rotation, "position_angle": 0.0 if i == 0 else rng.uniform(-180, 360),
                       "pressure_angle": rng.uniform(14, 30), "helix_angle": rng.choice([0.0, rng.uniform(-30, 30)]),
                       "stiffness": 10 ** rng.uniform(8, 9),
                       "pinion": body(rp, shafts[i - 1]["diameter"] if i > 0 else 0.0),
                       "gear": body(rg, shafts[i]["diameter"] if i < n - 1 else 0.0)})
        rotation = rng.choice(["cw", "ccw"])
    return {"material": {"youngs_modulus": 2.06e11, "poisson_ratio": 0.3, "density": 7850.0},
            "engine": {"inertia": rng.uniform(0.01, 0.5), "torsional_stiffness": rng.choice([0.0, 2e3])},
            "load": {"inertia": rng.uniform(0.01, 0.5), "torsional_stiffness": rng.uniform(1e3, 1e4)},
            "mesh": meshes, "countershaft": shafts}


def toml_value(v):
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    return repr(float(v)) if isinstance(v, float) else str(v)


def to_toml(scene):
    out = []
    for t in ("material", "engine", "load"):
        out.append(f"[{t}]")
        out += [f"{k} = {toml_value(v)}" for k, v in scene[t].items()]
    for m in scene["mesh"]:
        out.append("[[mesh]]")
        out += [f"{k} = {toml_value(v)}" for k, v in m.items() if k not in ("pinion", "gear")]
        for side in ("pinion", "gear"):
            out.append(f"[mesh.{side}]")
            out += [f"{k} = {toml_value(v)}" for k, v in m[side].items()]
    for s in scene["countershaft"]:
        out.append("[[countershaft]]")
        out += [f"{k} = {toml_value(v)}" for k, v in s.items()]
    return "\n".join(out) + "\n"


def main():
    exe = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 2026)
    failures, worst = 0, 0.0
    worst_response = [0.0]
    with tempfile.TemporaryDirectory() as tmp:
        for case in range(count):
            scene = random_scene(rng)
            path = os.path.join(tmp, f"scene{case}.toml")
            with open(path, "w") as f:
                f.write(to_toml(scene))
            out = os.path.join(tmp, f"scene{case}.json")
            run = subprocess.run([exe, "modes", "-q", path, "--json", out], capture_output=True, text=True)
            if run.returncode != 0:
                print(f"case {case}: gearvib exited {run.returncode}: {run.stderr.strip()}")
                failures += 1
                continue
            with open(out) as f:
                result = json.load(f)
            dofs, ref = frequencies(scene)
            ok = result["dofs"] == dofs and sum(1 for x in ref if x == 0.0) == result["rigid_body_modes"]
            for a, b in zip(result["frequencies_hz"], ref):
                if b > 0.0:
                    err = abs(a - b) / b
                    worst = max(worst, err)
                    ok &= err <= RTOL
                else:
                    ok &= a == 0.0
            if not ok:
                failures += 1
                print(f"case {case}: mismatch, dofs {result['dofs']} vs {dofs}, rigid "
                      f"{result['rigid_body_modes']} vs {sum(1 for x in ref if x == 0.0)}\n{to_toml(scene)}")
            if case < 8:  # forced response on the first scenes (the direct solve is slow in Python)
                csv = os.path.join(tmp, f"scene{case}.csv")
                freqs = [137.0, 911.0, 2333.0, 4100.0]
                ok_r = True
                for f_hz in freqs:
                    args = [exe, "response", "-q", path, "--axis", "excitation", "--unit-error", "--harmonics", "1",
                            "--damping", "0.03", "--from", repr(f_hz), "--to", repr(f_hz * (1 + 1e-9)), "--points", "2",
                            "--csv", csv]
                    run = subprocess.run(args, capture_output=True, text=True)
                    if run.returncode != 0:
                        print(f"case {case}: response exited {run.returncode}: {run.stderr.strip()}")
                        ok_r = False
                        break
                    with open(csv) as f:
                        got = [float(v) for v in f.read().splitlines()[1].split(",")[1:]]
                    ref = mesh_forces(scene, 0.03, [f_hz])[0]
                    for a, b in zip(got, ref):
                        err = abs(a - b) / b
                        worst_response[0] = max(worst_response[0], err)
                        ok_r &= err <= RTOL
                if not ok_r:
                    failures += 1
                    print(f"case {case}: forced response mismatch\n{to_toml(scene)}")
    print(f"lumped reference: {count - failures} passed, {failures} failed "
          f"(worst relative frequency difference {worst:.1e}, worst mesh-force difference "
          f"{worst_response[0]:.1e}, tolerance {RTOL:.0e})")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
