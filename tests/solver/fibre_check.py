#!/usr/bin/python3
"""CalculiX checks of the fibre field (issue 27): strongly orthotropic wood whose L axis follows
each element's own fibre bends as beam theory with E_L along the centre line says.

usage: fibre_check.py ARBORMESH CCX WORKDIR CASE

CASE:
  curved_cantilever  a slender quarter circle (radius 1 m, section radius 0.04 m) swept from a
                     skeleton of 91 nodes, clamped at its base, a tip load in its plane: the tip
                     deflection within 3% of Castigliano's on the arc (bending, axial force and
                     shear, E_L and G_L along the arc). The same mesh with one fibre direction for
                     the whole piece (its representative fibre from the .parts.json sidecar, the
                     chord: what the deck carried before issue 27), written here into a copy of
                     the deck, must be off by more than 30%.
  y_tree             a Y-tree whose arms are long against its joint: each arm loaded at its tip
                     across it, in turn; the tip deflection within 5% of the frame's beam theory
                     (Castigliano along the skeleton, trunk and arm, E_L along each). With one
                     fibre per piece (the joint's the mean of its branches' axes) the joint is
                     soft across the arms: off by more than 20%.
Both with --order 2 (C3D10) and a transversely isotropic wood (E_L = 20 E_R = 20 E_T, G_LR =
G_LT) from a --materials rule file, so that the radial axis's turn about L does not matter.
Prints 'N passed, N failed'; exits 77 with 'SKIPPED: ...' when ccx is absent.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ccx_model  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import checks  # noqa: E402
from checks import check, run_checks, skip  # noqa: E402

checks.show_passes = True


# Strongly orthotropic wood, transversely isotropic about L.
WOOD = {"name": "strong_fibre", "E_L": 1.0e10, "E_R": 5.0e8, "E_T": 5.0e8, "nu_LR": 0.4, "nu_LT": 0.4,
        "nu_RT": 0.5, "G_LR": 7.0e8, "G_LT": 7.0e8, "G_RT": 1.7e8, "density": 600}
KAPPA = 6 * (1 + 0.4) / (7 + 6 * 0.4)  # circular section (Cowper)


def mesh(exe, swc, work, stem, extra):
    rules = os.path.join(work, "wood.json")
    with open(rules, "w") as f:
        json.dump({"materials": [WOOD], "default": WOOD["name"]}, f)
    out = os.path.join(work, stem + ".inp")
    cmd = [exe, "mesh", swc, "-o", out, "--order", "2", "--materials", rules, "--tip-cap-height", "0",
           "--report", os.path.join(work, stem + ".json"), "-q"] + extra
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("arbormesh failed (%d): %s" % (r.returncode, r.stderr.strip()))
    print("meshed %s in %.1f s" % (os.path.basename(swc), time.time() - t0))
    return out, json.load(open(os.path.join(work, stem + ".parts.json")))


def end_faces(m, point, axis, radius):
    """Consistent load weights of the flat end face at `point` across `axis`: the BARK faces
    turned along the axis within a radius of the point (a uniform traction on a 6-node triangle
    loads only its mid-edge nodes, a third of its area each)."""
    weights = {}
    bark = m.surfaces["BARK"]
    vec = m.face_force_vectors(bark)
    for (e, f), v in zip(bark, vec):
        nodes = m.face_nodes(e, f)
        x = m.points(nodes)
        area = np.linalg.norm(v)
        if v.dot(axis) < 0.99 * area or np.linalg.norm(x[:3].mean(axis=0) - point) > 1.5 * radius:
            continue
        for n in nodes[3:]:
            weights[n] = weights.get(n, 0.0) + area / 3.0
    return weights


def tip_deflection(ccx, work, job, mesh_file, weights, force):
    """CalculiX under a uniform traction `force` (a vector, N) on the tip face: the face's
    area-weighted displacement along the force."""
    total = sum(weights.values())
    ids = sorted(weights)
    nset = "*NSET, NSET=TIP\n" + "".join(", ".join(str(i) for i in ids[k:k + 16]) + "\n" for k in range(0, len(ids), 16))
    cload = "".join("%d, %d, %.17g\n" % (n, d + 1, force[d] * w / total)
                    for n, w in sorted(weights.items()) for d in range(3) if force[d] != 0)
    deck = ("*INCLUDE, INPUT=%s\n%s*BOUNDARY\nBASE, 1, 3, 0.\n*STEP\n*STATIC\n*CLOAD\n%s*NODE PRINT, NSET=TIP\nU\n"
            "*END STEP\n" % (os.path.basename(mesh_file), nset, cload))
    t0 = time.time()
    dat, _ = ccx_model.run_ccx(ccx, work, job, deck)
    u = ccx_model.nodal_values(dat, "displacements")
    d = sum(w * np.dot(u[n][:3], force) for n, w in weights.items()) / (total * np.linalg.norm(force))
    return d, time.time() - t0


def constant_fibre_deck(mesh_file, out_file, m, sidecar):
    """A copy of the deck whose every element has its piece's representative fibre (one
    direction per piece) as L: the *DISTRIBUTION rows rewritten."""
    piece_of = {}
    for piece in sidecar["pieces"]:
        name = piece["name"].upper()
        for e in m.elsets.get(name, []):
            piece_of[e] = np.array(piece["fibre"], float)
    lines, inside = [], False
    for line in open(mesh_file):
        if line.startswith("*"):
            inside = line.upper().startswith("*DISTRIBUTION")
            first = True
        elif inside and not line.startswith("**"):
            if first:
                first = False  # the default row
            else:
                e = int(line.split(",")[0])
                l = piece_of[e] / np.linalg.norm(piece_of[e])
                r = np.cross(l, [0.0, 1.0, 0.0] if abs(l[1]) < 0.9 else [1.0, 0.0, 0.0])
                r /= np.linalg.norm(r)
                line = "%d, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g\n" % (e, *l, *r)
        lines.append(line)
    with open(out_file, "w") as f:
        f.writelines(lines)


def beam_deflection(path, radius, tip, force, samples=400):
    """Castigliano's tip deflection along `force` of a frame of round beams along the polyline
    `path` (base clamped, radii per point), loaded by `force` at `tip`: bending (E_L I), torsion
    (G_LT J), axial force (E_L A) and shear (kappa G_LT A) energies, midpoint rule per segment."""
    e_l, g = WOOD["E_L"], WOOD["G_LT"]
    p = np.linalg.norm(force)
    total = 0.0
    for a, b, ra, rb in zip(path[:-1], path[1:], radius[:-1], radius[1:]):
        seg = b - a
        length = np.linalg.norm(seg)
        t = seg / length
        for k in range(samples):
            s = (k + 0.5) / samples
            x = a + s * seg
            r = ra + s * (rb - ra)
            area, inertia = math.pi * r * r, math.pi * r ** 4 / 4
            moment = np.cross(tip - x, force)
            torsion = moment.dot(t)
            bending = moment - torsion * t
            axial = force.dot(t)
            shear = force - axial * t
            total += (bending.dot(bending) / (e_l * inertia) + torsion ** 2 / (g * 2 * inertia)
                      + axial ** 2 / (e_l * area) + shear.dot(shear) / (KAPPA * g * area)) * length / samples
    return total / p


def case_curved_cantilever(exe, ccx, work):
    big_r, r, n = 1.0, 0.04, 90
    swc = os.path.join(work, "quarter_circle.swc")
    with open(swc, "w") as f:
        f.write("# A quarter circle of radius %g m in the x-z plane, rising from the origin (fibre_check.py).\n"
                "# unit: m\n" % big_r)
        for k in range(n + 1):
            phi = 0.5 * math.pi * k / n
            f.write("%d 1 %.17g 0 %.17g %g %d\n" % (k + 1, big_r * (1 - math.cos(phi)), big_r * math.sin(phi), r,
                                                    k if k > 0 else -1))
    mesh_file, sidecar = mesh(exe, swc, work, "arc", ["--segments-per-circumference", "16"])
    m = ccx_model.InpMesh(mesh_file)
    check(m.element_type == "C3D10", "the deck has C3D10 elements (%d)" % len(m.elements))
    tip = np.array([big_r, 0.0, big_r])
    weights = end_faces(m, tip, np.array([1.0, 0.0, 0.0]), r)
    check(len(weights) > 10, "the tip face found (%d mid-edge nodes)" % len(weights))
    p = 100.0
    force = np.array([0.0, 0.0, -p])  # across the tip, in the arc's plane
    d, secs = tip_deflection(ccx, work, "arc_tip_load", mesh_file, weights, force)
    # Castigliano on the arc: M = P R cos(phi), N = -P cos(phi), V = P sin(phi).
    area, inertia = math.pi * r * r, math.pi * r ** 4 / 4
    e_l, g = WOOD["E_L"], WOOD["G_LT"]
    quarter = math.pi / 4
    bend = p * big_r ** 3 * quarter / (e_l * inertia)
    axial = p * big_r * quarter / (e_l * area)
    shear = p * big_r * quarter / (KAPPA * g * area)
    ref = bend + axial + shear
    arc = np.array([[big_r * (1 - math.cos(a)), 0, big_r * math.sin(a)] for a in np.linspace(0, math.pi / 2, 721)])
    numeric = beam_deflection(arc, np.full(len(arc), r), tip, force, samples=4)
    err = d / ref - 1
    print("quarter circle, tip load %.0f N: ccx %.6e m (%.1f s); Castigliano %.6e m (bending %.4e, axial %.2e, shear "
          "%.2e; the frame formula on the arc %.6e); error %+.2f%%" % (p, d, secs, ref, bend, axial, shear, numeric,
                                                                        100 * err))
    check(abs(numeric / ref - 1) < 1e-3, "the frame formula agrees with the closed form on the arc")
    check(abs(err) < 0.03, "curved cantilever with the element fibres: within 3%% of Castigliano (%+.2f%%)" % (100 * err))
    # The same mesh with one fibre for the whole piece (the chord).
    chord = np.array(sidecar["pieces"][0]["fibre"], float)
    const_file = os.path.join(work, "arc_one_fibre.inp")
    constant_fibre_deck(mesh_file, const_file, m, sidecar)
    d1, _ = tip_deflection(ccx, work, "arc_one_fibre_tip_load", const_file, weights, force)
    err1 = d1 / ref - 1
    print("one fibre for the piece (%s, %.0f degrees from the base's tangent): ccx %.6e m, error %+.1f%%"
          % (np.round(chord, 4), math.degrees(math.acos(abs(chord[2]))), d1, 100 * err1))
    check(abs(err1) > 0.30, "one fibre per piece is off by far more (%+.1f%%)" % (100 * err1))


Y_ARM = 3.0


def case_y_tree(exe, ccx, work):
    # Trunk 1 m (radius 0.06) forking at (0, 0, 1) into two arms of 3 m (radius 0.04), 35 degrees
    # either side of the vertical, a node every 0.25 m.
    r_trunk, r_arm, half = 0.06, 0.04, math.radians(35)
    nodes = [(np.array([0.0, 0.0, z]), r_trunk, k - 1 if k > 0 else -1) for k, z in enumerate(np.linspace(0, 1, 5))]
    fork = len(nodes) - 1
    arms = []
    for side in (-1, 1):
        axis = np.array([side * math.sin(half), 0.0, math.cos(half)])
        parent = fork
        for k in range(1, 13):
            nodes.append((nodes[fork][0] + axis * Y_ARM * k / 12, r_arm, parent))
            parent = len(nodes) - 1
        arms.append((axis, parent))
    swc = os.path.join(work, "y_tree.swc")
    with open(swc, "w") as f:
        f.write("# A Y-tree with arms long against its joint (fibre_check.py).\n# unit: m\n")
        for i, (x, r, parent) in enumerate(nodes):
            f.write("%d 1 %.17g %.17g %.17g %g %d\n" % (i + 1, x[0], x[1], x[2], r, parent + 1 if parent >= 0 else -1))
    mesh_file, sidecar = mesh(exe, swc, work, "y", ["--segments-per-circumference", "16"])
    m = ccx_model.InpMesh(mesh_file)
    check(m.element_type == "C3D10", "the deck has C3D10 elements (%d)" % len(m.elements))
    joints = [p for p in sidecar["pieces"] if p["kind"] == "joint"]
    check(len(joints) == 1, "one joint (%s)" % [p["name"] for p in joints])
    p = 200.0
    const_file = os.path.join(work, "y_one_fibre.inp")
    constant_fibre_deck(mesh_file, const_file, m, sidecar)
    for side, (axis, tip_node) in zip(("left", "right"), arms):
        tip = nodes[tip_node][0]
        weights = end_faces(m, tip, axis, r_arm)
        check(len(weights) > 10, "%s arm: the tip face found (%d mid-edge nodes)" % (side, len(weights)))
        across = np.cross(axis, [0.0, 1.0, 0.0])  # in the tree's plane, across the arm
        force = p * across / np.linalg.norm(across)
        d, secs = tip_deflection(ccx, work, "y_%s" % side, mesh_file, weights, force)
        path = np.array([nodes[0][0], nodes[fork][0], tip])
        # The trunk up to the fork, the arm beyond it (the joint as the skeleton's node).
        ref = (beam_deflection(path[:2], np.array([r_trunk, r_trunk]), tip, force)
               + beam_deflection(path[1:], np.array([r_arm, r_arm]), tip, force))
        arm_only = beam_deflection(path[1:], np.array([r_arm, r_arm]), tip, force)
        err = d / ref - 1
        print("%s arm, %.0f N across its tip: ccx %.6e m (%.1f s); beam theory %.6e m (the arm alone, clamped at the "
              "fork: %.6e); error %+.2f%%" % (side, p, d, secs, ref, arm_only, 100 * err))
        check(abs(err) < 0.05, "%s arm: tip deflection within 5%% of the beam with E_L along it (%+.2f%%)"
              % (side, 100 * err))
        # One fibre per piece: the arms and the trunk are straight (their chords are right), the
        # joint has the mean of its branches' axes, 35 degrees off each arm.
        d1, _ = tip_deflection(ccx, work, "y_%s_one_fibre" % side, const_file, weights, force)
        err1 = d1 / ref - 1
        print("%s arm with one fibre per piece: ccx %.6e m, error %+.1f%%" % (side, d1, 100 * err1))
        check(abs(err1) > 0.20, "%s arm: one fibre per piece is off by far more (%+.1f%%)" % (side, 100 * err1))


def main():
    exe, ccx, work, case = sys.argv[1:5]
    if not shutil.which(ccx) and not os.path.exists(ccx):
        skip("CalculiX (ccx) not found; install calculix-ccx to run the solver checks")
    os.makedirs(work, exist_ok=True)
    {"curved_cantilever": case_curved_cantilever, "y_tree": case_y_tree}[case](exe, ccx, work)


if __name__ == "__main__":
    run_checks(main)
