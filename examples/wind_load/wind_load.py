#!/usr/bin/python3
"""Wind load on a tree in CalculiX, from the skeleton file to the answers, in one command.

    examples/wind_load/wind_load.py [TREE] [--wind-speed 25] [--materials rules.json] ...

1. meshes TREE with `arbormesh mesh --order 2` into a CalculiX model (tree.inp: C3D10 elements,
   per-element fibre frames, materials, NSET BASE, SURFACE BARK);
2. writes the analysis deck wind.inp: base clamped, gravity, and a wind pressure on every bark
   face facing the wind, from a power-law wind profile U(z) = U_ref (z / z_ref)^alpha:
       p = c_p * 1/2 rho_air U(z)^2 * cos(angle between the wind and the face's inward normal)
   with c_p = 1.2 * 4/pi, so that a round stem gets a drag coefficient of 1.2;
   then a *FREQUENCY step;
3. runs ccx and prints the displacement of the highest point, the bending moment at the base
   (from the reaction forces) and the first three natural frequencies.
Needs python3 with numpy and CalculiX (Debian: calculix-ccx).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
FACES = {1: (0, 1, 2), 2: (0, 3, 1), 3: (1, 3, 2), 4: (2, 3, 0)}  # CalculiX tetrahedron faces (corners)


def read_inp(path):
    """Node coordinates {id: xyz}, element connectivity {id: nodes}, node sets, surfaces."""
    nodes, elements, nsets, surfaces = {}, {}, {}, {}
    mode = name = None
    for line in open(path):
        s = line.strip()
        if not s or s.startswith("**"):
            continue
        if s.startswith("*"):
            parts = [p.strip() for p in s.split(",")]
            params = dict(p.split("=", 1) for p in parts[1:] if "=" in p)
            mode = {"*NODE": "node", "*ELEMENT": "element", "*NSET": "nset", "*SURFACE": "surface"}.get(parts[0].upper())
            name = params.get("NSET", params.get("NAME", "")).upper()
            if mode == "nset":
                nsets.setdefault(name, [])
            if mode == "surface":
                surfaces.setdefault(name, [])
            continue
        f = [p.strip() for p in s.split(",") if p.strip()]
        if mode == "node":
            nodes[int(f[0])] = np.array([float(x) for x in f[1:4]])
        elif mode == "element":
            elements[int(f[0])] = [int(x) for x in f[1:]]
        elif mode == "nset":
            nsets[name].extend(int(x) for x in f)
        elif mode == "surface":
            surfaces[name].append((int(f[0]), int(f[1][1:])))
    return nodes, elements, nsets, surfaces


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tree", nargs="?", default=os.path.join(ROOT, "examples/trees/straight_trunk.swc"),
                    help="tree file (MTG, SWC, QSM, ...; lengths in m or give --to-unit m through --mesh-options)")
    ap.add_argument("--arbormesh", default=os.path.join(ROOT, "build/app/arbormesh"), help="the arbormesh binary")
    ap.add_argument("--ccx", default="ccx", help="the CalculiX binary")
    ap.add_argument("--workdir", default="wind_load_run", help="where the mesh, deck and results go")
    ap.add_argument("--materials", help="material rule file (default: green walnut, see README)")
    ap.add_argument("--wind-speed", type=float, default=25.0, help="U_ref, m/s at z_ref (default 25)")
    ap.add_argument("--z-ref", type=float, default=10.0, help="reference height, m (default 10)")
    ap.add_argument("--alpha", type=float, default=0.2, help="power-law exponent of the profile (default 0.2)")
    ap.add_argument("--wind-direction", type=float, nargs=3, default=(1.0, 0.0, 0.0), help="wind direction vector")
    ap.add_argument("--mesh-options", default="", help="extra arbormesh mesh options, e.g. '--min-radius 0.02'")
    a = ap.parse_args()
    if not shutil.which(a.ccx) and not os.path.exists(a.ccx):
        sys.exit("wind_load: CalculiX not found (%s); install calculix-ccx" % a.ccx)
    os.makedirs(a.workdir, exist_ok=True)
    mesh = os.path.join(a.workdir, "tree.inp")
    cmd = [a.arbormesh, "mesh", a.tree, "-o", mesh, "--order", "2", "-q"] + a.mesh_options.split()
    if a.materials:
        cmd += ["--materials", a.materials]
    print("meshing:", " ".join(cmd))
    r = subprocess.run(cmd)
    if r.returncode != 0:
        sys.exit("wind_load: arbormesh failed (status %d)" % r.returncode)

    nodes, elements, nsets, surfaces = read_inp(mesh)
    wind = np.array(a.wind_direction, float)
    wind /= np.linalg.norm(wind)
    base = np.array([nodes[n] for n in nsets["BASE"]])
    z0 = base[:, 2].mean()  # ground level: the base cap
    rho_air, cp = 1.225, 1.2 * 4 / math.pi
    dload, force = [], np.zeros(3)
    for e, f in surfaces["BARK"]:
        conn = elements[e]
        x = np.array([nodes[conn[k]] for k in FACES[f]])
        other = nodes[conn[6 - sum(FACES[f])]]
        n = np.cross(x[1] - x[0], x[2] - x[0])
        if np.dot(n, x.mean(axis=0) - other) < 0:
            n = -n  # outward
        area = 0.5 * np.linalg.norm(n)
        n /= 2 * area
        facing = -np.dot(n, wind)
        if facing <= 0:
            continue
        height = max(x[:, 2].mean() - z0, 0.01 * a.z_ref)
        u = a.wind_speed * (height / a.z_ref) ** a.alpha
        p = cp * 0.5 * rho_air * u * u * facing
        dload.append("%d, P%d, %.6g\n" % (e, f, p))
        force += -p * area * n
    top = max(nodes, key=lambda k: nodes[k][2])
    deck = ["** wind load on %s: U_ref %.1f m/s at %.1f m, alpha %.2f, direction %s\n"
            % (os.path.basename(a.tree), a.wind_speed, a.z_ref, a.alpha, wind),
            "*INCLUDE, INPUT=tree.inp\n*NSET, NSET=TOP\n%d\n" % top,
            "*BOUNDARY\nBASE, 1, 3, 0.\n",
            "*STEP\n*STATIC\n*DLOAD\nEALL, GRAV, 9.81, 0., 0., -1.\n*DLOAD\n"] + dload + [
            "*NODE PRINT, NSET=TOP\nU\n*NODE PRINT, NSET=BASE\nRF\n*NODE FILE\nU\n*EL FILE\nS\n*END STEP\n",
            "*STEP\n*FREQUENCY\n3\n*NODE FILE\nU\n*END STEP\n"]
    with open(os.path.join(a.workdir, "wind.inp"), "w") as f:
        f.writelines(deck)
    print("running CalculiX on %s (%d elements, %d loaded bark faces)" % (os.path.join(a.workdir, "wind.inp"),
                                                                         len(elements), len(dload)))
    r = subprocess.run([a.ccx, "-i", "wind"], cwd=a.workdir, capture_output=True, text=True)
    open(os.path.join(a.workdir, "ccx.log"), "w").write(r.stdout + r.stderr)
    if r.returncode != 0 or "*ERROR" in r.stdout:
        sys.exit("wind_load: ccx failed, see %s" % os.path.join(a.workdir, "ccx.log"))

    dat = open(os.path.join(a.workdir, "wind.dat")).read().splitlines()
    # The static step's prints come first; the frequency step repeats them per mode (ignored).
    u_top, rf, freqs, block, static = None, {}, [], None, True
    for line in dat:
        s = line.split()
        if line.strip().startswith("displacements") and static:
            block = "u"
        elif line.strip().startswith("forces") and static:
            block = "rf"
        elif "E I G E N V A L U E   O U T P U T" in line:
            block, static = "f", False
        elif "P A R T I C I P A T I O N" in line or (not static and line.strip().startswith(("displacements", "forces"))):
            block = None
        elif block == "u" and len(s) == 4 and s[0].isdigit():
            u_top = np.array([float(v) for v in s[1:]])
        elif block == "rf" and len(s) == 4 and s[0].isdigit():
            rf[int(s[0])] = np.array([float(v) for v in s[1:]])
        elif block == "f" and len(s) in (4, 5) and s[0].isdigit():
            freqs.append(float(s[3]))
    centre = base.mean(axis=0)
    moment = sum(np.cross(nodes[n] - centre, v) for n, v in rf.items())
    total_rf = sum(rf.values())
    horizontal = moment - np.dot(moment, [0, 0, 1]) * np.array([0, 0, 1])
    print("\nwind force on the bark: %s N (|F| %.1f N); base reaction %s N"
          % (np.round(force, 1), np.linalg.norm(force), np.round(total_rf, 1)))
    print("displacement of the highest point (node %d, z = %.2f m): %s m, |u| = %.4f m"
          % (top, nodes[top][2], np.round(u_top, 5), np.linalg.norm(u_top)))
    print("bending moment at the base: %.1f N m (about %s)" % (np.linalg.norm(horizontal), np.round(centre, 3)))
    print("first three natural frequencies: %s Hz" % ", ".join("%.3f" % f for f in freqs[:3]))


if __name__ == "__main__":
    main()
