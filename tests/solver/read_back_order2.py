#!/usr/bin/python3
"""Independent read-back of second-order arbormesh outputs with meshio and the gmsh Python API.

usage: read_back_order2.py ARBORMESH INPUT WORKDIR
(INPUT: examples/trees/straight_trunk.swc, 5 m x 0.15 m with its hemispherical tip)

Meshes INPUT with --order 2 to .msh 4.1, .msh 2.2, .vtu and .inp and checks: meshio reads
tetra10 and triangle6 cells; the .msh files and the .vtu hold the same nodes and elements;
every mesh edge has exactly one mid-edge node, shared by all its elements (conforming); every
element has a positive Jacobian at its nodes and Gauss points, computed here and by gmsh itself
(which also checks that the node order is the one Gmsh expects); physical names are kept in
MSH 2.2; material_id is there; on the hemispherical tip mid-edge nodes sit on the sphere (to 1e-9
of its radius: the branch gives them on its cap). Prints 'N passed, N failed'.
"""
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402
EDGES = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]  # VTK / meshio tetra10 order


def jacobian_dets(x):
    """det J of tetra10 elements x (n, 10, 3) at the corners, edge midpoints and 4 Gauss points."""
    a, b = 0.1381966011250105, 0.5854101966249685
    pts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (.5, 0, 0), (.5, .5, 0), (0, .5, 0), (0, 0, .5), (.5, 0, .5),
           (0, .5, .5), (a, a, a), (b, a, a), (a, b, a), (a, a, b)]
    out = []
    for p in pts:
        l = [1 - sum(p), p[0], p[1], p[2]]
        grad = np.zeros((10, 3))
        for k in range(3):
            dl = [-1.0] + [1.0 if j == k else 0.0 for j in range(3)]
            for i in range(4):
                grad[i, k] = (4 * l[i] - 1) * dl[i]
            for m, (i, j) in enumerate(EDGES):
                grad[4 + m, k] = 4 * (dl[i] * l[j] + l[i] * dl[j])
        out.append(np.linalg.det(np.einsum("nik,ij->nkj", x, grad)))
    return np.array(out).T


def run(exe, inp, out, extra):
    r = subprocess.run([exe, "mesh", inp, "-o", out, "--order", "2", "-q"] + extra, capture_output=True, text=True)
    check(r.returncode == 0, "arbormesh %s: status %d %s" % (os.path.basename(out), r.returncode, r.stderr.strip()))
    return r.returncode == 0


def main():
    exe, inp, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    stem = os.path.join(work, "mesh")
    r = subprocess.run([exe, "mesh", inp, "-o", stem + ".msh", "-o", stem + ".vtu", "-o", stem + ".inp", "--order", "2",
                        "--report", stem + ".json", "-q"], capture_output=True, text=True)
    check(r.returncode == 0, "arbormesh exit status %d: %s" % (r.returncode, r.stderr.strip()))
    if r.returncode != 0 or not run(exe, inp, stem + "22.msh", ["--msh-version", "2.2"]):
        return
    rep = json.load(open(stem + ".json"))["trees"][0]
    nt = rep["volume"]["tetrahedra"]
    import meshio
    msh, msh22, vtu = meshio.read(stem + ".msh"), meshio.read(stem + "22.msh"), meshio.read(stem + ".vtu")
    tets = {name: np.concatenate([c.data for c in m.cells if c.type == "tetra10"]) if any(
        c.type == "tetra10" for c in m.cells) else np.zeros((0, 10), int) for name, m in
        (("msh", msh), ("msh22", msh22), ("vtu", vtu))}
    for name, t in tets.items():
        check(len(t) == nt, "%s: %d tetra10 cells (expected %d)" % (name, len(t), nt))
    check(all(c.type in ("tetra10", "triangle6") for c in msh.cells), "msh cells are tetra10 and triangle6 only")
    check(np.array_equal(tets["msh"], tets["vtu"]) and np.array_equal(tets["msh"], tets["msh22"]),
          "msh 4.1, msh 2.2 and vtu hold the same elements, node for node")
    check(np.array_equal(msh.points, vtu.points) and np.array_equal(msh.points, msh22.points),
          "msh 4.1, msh 2.2 and vtu hold the same nodes")
    check(len(msh.points) == rep["second_order"]["nodes"], "node count matches the report")
    t, x = tets["msh"], msh.points
    # Conformity: one mid-edge node per edge, whichever element it is seen from.
    mid_of = {}
    consistent = True
    for row in t:
        for m, (i, j) in enumerate(EDGES):
            key = (min(row[i], row[j]), max(row[i], row[j]))
            consistent &= mid_of.setdefault(key, row[4 + m]) == row[4 + m]
    check(consistent, "every edge has one mid-edge node shared by all its elements")
    check(len(set(mid_of.values())) == len(mid_of), "no mid-edge node sits on two edges")
    check(len(np.unique(t)) == len(x), "every node is used")
    # Mid-edge nodes near their edge's midpoint (curved boundary: within a few % of the edge).
    ends = np.array(list(mid_of.keys()))
    mids = np.array(list(mid_of.values()))
    off = np.linalg.norm(x[mids] - 0.5 * (x[ends[:, 0]] + x[ends[:, 1]]), axis=1)
    length = np.linalg.norm(x[ends[:, 0]] - x[ends[:, 1]], axis=1)
    check((off / length).max() < 0.1, "mid-edge nodes within 10%% of their edge's length from its midpoint "
          "(max %.3f)" % (off / length).max())
    check((off > 1e-12 * length).sum() > 0, "some boundary mid-edge nodes are curved onto the surface")
    # The rounded tip (a hemisphere of the trunk's radius on the top of the 5 m x 0.15 m trunk):
    # its mid-edge nodes are on the sphere, where straight edges would miss it by their sagitta.
    tri6 = np.concatenate([c.data for c in msh.cells if c.type == "triangle6"])
    centre, radius = np.array([0.0, 0.0, 4.85]), 0.15
    dist = np.linalg.norm(x[tri6] - centre, axis=2)
    cap = np.all(np.abs(dist[:, :3] - radius) < 1e-9, axis=1) & np.all(x[tri6[:, :3], 2] > centre[2] + 1e-6, axis=1)
    if cap.any():
        dev = np.abs(dist[cap, 3:] - radius).max()
        a, b = x[tri6[cap][:, [0, 1, 2]]], x[tri6[cap][:, [1, 2, 0]]]
        sag = (radius - np.linalg.norm(0.5 * (a + b) - centre, axis=2)).max()
        check(dev < 1e-9 * radius and sag > 1e-4 * radius,
              "tip cap: mid-edge nodes within %.2e m of the sphere (straight edges: %.2e m)" % (dev, sag))
    else:
        check(False, "the trunk has a hemispherical tip cap")
    dets = jacobian_dets(x[t])
    check(dets.min() > 0, "Jacobian positive at every node and Gauss point (min %.3e)" % dets.min())
    # Names and data.
    check({"bark", "base", "trunk_0"} <= set(msh22.field_data), "MSH 2.2 keeps the physical names: %s"
          % sorted(msh22.field_data))
    check("material_id" in vtu.cell_data and "material_id" in msh.cell_data, "material_id in .vtu and .msh")
    deck = open(stem + ".inp").read()
    check("TYPE=C3D10" in deck and "*NSET, NSET=BASE" in deck and "*SURFACE, NAME=BARK" in deck,
          ".inp has C3D10 elements, BASE and BARK")
    # gmsh's own reader and its own Jacobians (wrong node order would fold elements).
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    for f in (stem + ".msh", stem + "22.msh"):
        gmsh.open(f)
        etypes, etags, _ = gmsh.model.mesh.getElements(3)
        check(list(etypes) == [11] and sum(len(e) for e in etags) == nt, "gmsh reads %d type-11 elements from %s"
              % (sum(len(e) for e in etags), os.path.basename(f)))
        local, weights = gmsh.model.mesh.getIntegrationPoints(11, "Gauss4")
        _, gdets, _ = gmsh.model.mesh.getJacobians(11, local)
        check(len(gdets) > 0 and min(gdets) > 0, "gmsh: Jacobian positive at the Gauss points (min %.3e)" % min(gdets))
        names = {gmsh.model.getPhysicalName(d, tg) for d, tg in gmsh.model.getPhysicalGroups()}
        check({"bark", "base", "trunk_0"} <= names, "gmsh sees the physical names in %s" % os.path.basename(f))
        gmsh.clear()
    gmsh.finalize()


if __name__ == "__main__":
    run_checks(main)
