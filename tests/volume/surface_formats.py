#!/usr/bin/python3
"""Every surface format arbormesh writes, read by the readers its users have.

usage: surface_formats.py ARBORMESH CGAL_CHECK TETGEN_READ INPUT WORKDIR

Meshes INPUT's closed surface to .obj, .ply, .stl and .off in one run, then for each file:
meshio reads the same points and triangles as the report counts, a closed surface with every
directed edge once (consistently oriented, outward: positive enclosed volume equal to the
report's); CGAL's reader (arbormesh_surface_check) finds a closed, outward, triangulated mesh
without self-intersections; Gmsh's own reader (its formats: .ply, .stl) reads the triangles;
TetGen's own readers (.off, .ply; its STL reader takes ASCII only, arbormesh writes binary STL)
read the points and facets and tetrahedralize them. All four files hold the same triangles:
exactly, and for .stl (single precision) the .obj's coordinates rounded to float.
"""
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402

FORMATS = ("obj", "ply", "stl", "off")


def canonical(points, tris):
    """The surface as a sorted list of triangles by their corner coordinates: independent of
    the order of points and faces."""
    faces = [tuple(sorted(map(tuple, points[t]))) for t in tris]
    return sorted(faces)


def main():
    exe, cgal_check, tetgen_read, inp, work = sys.argv[1:6]
    os.makedirs(work, exist_ok=True)
    stem = os.path.join(work, "tree")
    cmd = [exe, "mesh", inp, "-q", "--report", stem + ".json"]
    for ext in FORMATS:
        cmd += ["-o", stem + "." + ext]
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, "arbormesh exit status %d: %s" % (r.returncode, r.stderr.strip()))
    if r.returncode != 0:
        return
    surface = json.load(open(stem + ".json"))["trees"][0]["surface"]
    nv, nt, volume = surface["vertices"], surface["triangles"], surface["enclosed_volume"]

    import meshio
    import gmsh
    reference = None
    for ext in FORMATS:
        path = stem + "." + ext
        m = meshio.read(path)
        tris = np.concatenate([c.data for c in m.cells if c.type == "triangle"])
        pts = np.asarray(m.points, dtype=float)
        check(len(pts) == nv, "%s: meshio reads %d points (report: %d)" % (ext, len(pts), nv))
        check(len(tris) == nt and all(c.type == "triangle" for c in m.cells),
              "%s: meshio reads %d triangles and nothing else (report: %d)" % (ext, len(tris), nt))
        directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
        _, counts = np.unique(directed, axis=0, return_counts=True)
        reverse = {tuple(e) for e in directed[:, ::-1]}
        check(counts.max() == 1 and all(tuple(e) in reverse for e in directed),
              "%s: closed and consistently oriented (every directed edge once, its reverse too)" % ext)
        enclosed = np.einsum("ij,ij->i", pts[tris[:, 0]], np.cross(pts[tris[:, 1]], pts[tris[:, 2]])).sum() / 6.0
        tol = 1e-5 if ext == "stl" else 1e-9
        check(abs(enclosed / volume - 1.0) < tol, "%s: encloses %.10g outward (report: %.10g)" % (ext, enclosed, volume))
        if reference is None:
            reference = (pts, tris)
        elif ext == "stl":  # single precision: the .obj's coordinates rounded to float, exactly
            check(canonical(pts.astype(np.float32), tris) == canonical(reference[0].astype(np.float32), reference[1]),
                  "stl: the .obj's triangles, its coordinates rounded to single precision")
        else:
            check(canonical(pts, tris) == canonical(*reference), "%s: the same triangles as the .obj, exactly" % ext)

        c = subprocess.run([cgal_check, path, "3"], capture_output=True, text=True)
        out = c.stdout
        check(c.returncode == 0 and "closed yes" in out and "outward yes" in out and "triangles yes" in out
              and "self-intersecting pairs 0" in out and ("faces %d vertices %d" % (nt, nv)) in out,
              "%s: CGAL reads a closed, outward, self-intersection-free surface of %d faces: %s" % (ext, nt, out.strip()))

        if ext in ("ply", "stl"):
            gmsh.initialize()
            gmsh.option.setNumber("General.Terminal", 0)
            try:
                gmsh.merge(path)
                _, tags, _ = gmsh.model.mesh.getElements(2)
                count = sum(len(t) for t in tags)
                nodes = len(gmsh.model.mesh.getNodes()[0])
                check(count == nt and nodes == nv,
                      "%s: Gmsh's reader gives %d triangles, %d nodes (expected %d, %d)" % (ext, count, nodes, nt, nv))
            finally:
                gmsh.finalize()

        # TetGen's STL reader takes ASCII only; arbormesh writes binary STL, as most tools do.
        if ext in ("off", "ply"):
            t = subprocess.run([tetgen_read, path], capture_output=True, text=True)
            figures = dict(line.split() for line in t.stdout.splitlines() if len(line.split()) == 2)
            check(t.returncode == 0 and int(figures.get("facets", -1)) == nt and int(figures.get("tetrahedra", 0)) > 0,
                  "%s: TetGen's reader reads %d facets and tetrahedralizes them: %s %s"
                  % (ext, nt, t.stdout.strip().replace("\n", ", "), t.stderr.strip()[-300:]))
            check(int(figures.get("points", -1)) == nv, "%s: TetGen reads %d points (expected %d)"
                  % (ext, int(figures.get("points", -1)), nv))


if __name__ == "__main__":
    run_checks(main)
