#!/usr/bin/python3
"""Independent read-back of arbormesh outputs with meshio and the gmsh Python API.

usage: read_back.py ARBORMESH INPUT WORKDIR [--also-binary] [extra arbormesh options...]

Meshes INPUT to .msh, .vtu and .ply, then checks with readers that are not arbormesh's:
the .msh and .vtu hold the same tetrahedra; every tetrahedron is tagged (part_id, a physical
volume); physical names trunk_0 / bark / base exist; the mesh is conforming (each interior
face in two tets, the boundary faces are exactly the bark + base triangles); the meshed volume
equals the enclosed volume of the written surface to 1e-9.
With --also-binary, the same input is meshed again to binary MSH 4.1, first and second order;
meshio must read the same nodes, elements, physical tags and element data from the binary file
as from the ASCII one, and gmsh must read it too.
Prints 'N passed, N failed'.
"""
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402


def tet_volumes(points, tets):
    a = points[tets[:, 1]] - points[tets[:, 0]]
    b = points[tets[:, 2]] - points[tets[:, 0]]
    c = points[tets[:, 3]] - points[tets[:, 0]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0


def min_dihedral_deg(points, tets):
    """Smallest dihedral angle of each tetrahedron, degrees (from its four face normals)."""
    p = points[tets]
    normals = []
    for k in range(4):
        a, b, c = (p[:, (k + i) % 4] for i in (1, 2, 3))
        n = np.cross(b - a, c - a)
        n *= np.sign(np.einsum("ij,ij->i", n, a - p[:, k]))[:, None]  # away from the opposite corner
        normals.append(n / np.linalg.norm(n, axis=1)[:, None])
    angles = [180.0 - np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normals[i], normals[j]), -1, 1)))
              for i in range(4) for j in range(i + 1, 4)]
    return np.min(angles, axis=0)


def main():
    exe, inp, work = sys.argv[1:4]
    extra = sys.argv[4:]
    also_binary = "--also-binary" in extra
    # Every piece meshed by the first attempt (the chosen mesher with the asked quality): a
    # fallback hides a mesher failure behind a coarser or different mesh.
    no_fallbacks = "--no-fallbacks" in extra
    extra = [a for a in extra if a not in ("--also-binary", "--no-fallbacks")]
    max_slivers = None
    if "--max-slivers" in extra:
        i = extra.index("--max-slivers")
        max_slivers = int(extra[i + 1])
        extra = extra[:i] + extra[i + 2:]
    os.makedirs(work, exist_ok=True)
    stem = os.path.join(work, "mesh")
    cmd = [exe, "mesh", inp, "-o", stem + ".msh", "-o", stem + ".vtu", "-o", stem + ".ply",
           "--report", stem + ".json", "-q"] + extra
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, "arbormesh exit status %d: %s" % (r.returncode, r.stderr.strip()))
    if r.returncode != 0:
        return
    report = json.load(open(stem + ".json"))

    import meshio
    msh = meshio.read(stem + ".msh")
    vtu = meshio.read(stem + ".vtu")
    ply = meshio.read(stem + ".ply")
    tets = np.concatenate([c.data for c in msh.cells if c.type == "tetra"])
    tris = np.concatenate([c.data for c in msh.cells if c.type == "triangle"])
    vtets = np.concatenate([c.data for c in vtu.cells if c.type == "tetra"])
    pts = msh.points
    nt = report["trees"][0]["volume"]["tetrahedra"]
    check(len(tets) == nt, "msh tetrahedra %d == report %d" % (len(tets), nt))
    check(len(vtets) == nt, "vtu tetrahedra %d == report %d" % (len(vtets), nt))
    check(len(pts) == report["trees"][0]["volume"]["nodes"], "node count matches the report")
    check(np.array_equal(np.sort(np.sort(tets, axis=1), axis=0), np.sort(np.sort(vtets, axis=1), axis=0)),
          "msh and vtu hold the same tetrahedra")
    check(np.allclose(pts, vtu.points, rtol=0, atol=0), "msh and vtu hold the same nodes")
    # Tag coverage: every tet has a part_id and a physical tag.
    part = np.concatenate([d for d, c in zip(vtu.cell_data["part_id"], vtu.cells) if c.type == "tetra"])
    check(len(part) == nt and part.min() >= 0, "every tetrahedron has a part_id")
    phys = msh.cell_data_dict["gmsh:physical"]
    check(len(phys["tetra"]) == nt and phys["tetra"].min() >= 1, "every tetrahedron is in a physical volume")
    names = {name: tuple(v) for name, v in msh.field_data.items()}
    check("bark" in names and "base" in names, "physical surfaces bark and base exist")
    check(any(n.startswith("trunk_") for n in names), "physical volume trunk_0 exists")
    for key in ("part_kind", "branch_order", "radius", "fibre"):
        check(key in vtu.cell_data, "vtu has cell array " + key)
    fib = np.concatenate([d for d, c in zip(vtu.cell_data["fibre"], vtu.cells) if c.type == "tetra"])
    check(np.allclose(np.linalg.norm(fib, axis=1), 1.0, atol=1e-12), "fibre directions are unit vectors")
    # Conformity.
    vol = tet_volumes(pts, tets)
    check(vol.min() > 0, "no inverted or flat tetrahedron (min volume %g)" % vol.min())
    all_faces = np.sort(np.concatenate([tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]],
                                        tets[:, [1, 2, 3]]]), axis=1)
    uniq, counts = np.unique(all_faces, axis=0, return_counts=True)
    check(counts.max() <= 2, "no face in more than two tetrahedra")
    free = {tuple(f) for f in uniq[counts == 1]}
    bnd = {tuple(f) for f in np.sort(tris, axis=1)}
    check(free == bnd, "boundary faces of the tets are exactly the bark and base triangles")
    used = np.zeros(len(pts), bool)
    used[tets.ravel()] = True
    check(used.all(), "no unused node")
    # Slivers, counted here from the file: the report's count, and at most --max-slivers.
    slivers = int((min_dihedral_deg(pts, tets) < 5.0).sum())
    check(slivers == report["trees"][0]["quality"]["tets_below_5deg"],
          "%d tetrahedra below 5 degrees, as the report says" % slivers)
    if max_slivers is not None:
        check(slivers <= max_slivers, "%d tetrahedra below 5 degrees (at most %d)" % (slivers, max_slivers))
    fallbacks = report["trees"][0]["volume"]["pieces_meshed_after_a_failure"]
    if no_fallbacks:
        check(not fallbacks, "every piece meshed at the first attempt: %s" % "; ".join(fallbacks))
    # Volume against the written surface (independent file).
    sp = ply.points
    st = np.concatenate([c.data for c in ply.cells if c.type == "triangle"])
    enclosed = np.einsum("ij,ij->i", sp[st[:, 0]], np.cross(sp[st[:, 1]], sp[st[:, 2]])).sum() / 6.0
    check(abs(vol.sum() / enclosed - 1.0) < 1e-9, "meshed volume %.12g == surface volume %.12g" % (vol.sum(), enclosed))
    # gmsh's own reader.
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(stem + ".msh")
    groups = gmsh.model.getPhysicalGroups()
    gnames = {gmsh.model.getPhysicalName(d, t) for d, t in groups}
    check({"bark", "base"} <= gnames, "gmsh sees physical groups bark and base")
    etypes, etags, _ = gmsh.model.mesh.getElements(3)
    count = sum(len(t) for t in etags)
    check(count == nt, "gmsh reads %d tetrahedra (expected %d)" % (count, nt))
    gmsh.finalize()
    if also_binary:
        check_binary(exe, inp, stem, msh, nt, extra)


def check_binary(exe, inp, stem, ascii_msh, nt, extra):
    """The binary MSH 4.1 file holds what the ASCII one does, and gmsh reads it."""
    import gmsh
    import meshio
    for order in (1, 2):
        path = "%s_binary_order%d.msh" % (stem, order)
        r = subprocess.run([exe, "mesh", inp, "-o", path, "--binary", "--order", str(order), "-q"] + extra,
                           capture_output=True, text=True)
        check(r.returncode == 0, "binary order %d: exit status %d: %s" % (order, r.returncode, r.stderr.strip()))
        if r.returncode != 0:
            continue
        with open(path, "rb") as f:
            f.readline()
            check(f.readline().split()[:2] == [b"4.1", b"1"], "binary order %d: header says MSH 4.1 binary" % order)
        b = meshio.read(path)
        kind = "tetra" if order == 1 else "tetra10"
        btets = np.concatenate([c.data for c in b.cells if c.type == kind])
        check(len(btets) == nt, "binary order %d: %d %s elements (expected %d)" % (order, len(btets), kind, nt))
        check({k: tuple(v) for k, v in b.field_data.items()} == {k: tuple(v) for k, v in ascii_msh.field_data.items()},
              "binary order %d: same physical names" % order)
        if order == 1:
            check(np.array_equal(b.points, ascii_msh.points), "binary: the same node coordinates, bit for bit")
            same_cells = len(b.cells) == len(ascii_msh.cells) and all(
                x.type == y.type and np.array_equal(x.data, y.data) for x, y in zip(b.cells, ascii_msh.cells))
            check(same_cells, "binary: the same element blocks and connectivity")
            for key, blocks in ascii_msh.cell_data.items():
                other = b.cell_data.get(key)
                check(other is not None and len(other) == len(blocks) and all(
                    np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(blocks, other)),
                      "binary: the same cell data '%s'" % key)
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        _, etags, _ = gmsh.model.mesh.getElements(3)
        check(sum(len(t) for t in etags) == nt, "binary order %d: gmsh reads %d volume elements" % (order, nt))
        gnames = {gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
        check({"bark", "base"} <= gnames, "binary order %d: gmsh sees bark and base" % order)
        gmsh.finalize()


if __name__ == "__main__":
    run_checks(main)
