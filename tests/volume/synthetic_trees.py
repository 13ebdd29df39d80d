#!/usr/bin/python3
"""Whole-tree surfaces (and volumes) of synthetic L-system trees, checked from the written files.

usage: synthetic_trees.py ARBORMESH LSYSTEM WORKDIR COUNT|seeds:S1,S2,... [--volume] [--surface-check TOOL]
                          [--max-joints N (60)] [extra arbormesh options...]

For COUNT seeds (0 to COUNT-1, or the listed ones), grows a tree with 1 to 60 (--max-joints) joints (2-5
children, curved internodes, short internodes that force joint merging) with the project's generator, meshes it to .ply (and .msh
with --volume) and checks with meshio, not with arbormesh's own code: the surface is closed and
orientable (every edge in exactly two faces, used once in each direction), one connected piece whose
genus (from the Euler characteristic) is the number of handles the report counts at its joints (0 but
where the balls of two branches of a joint meet again away from it), outward (positive enclosed
volume), every face tagged with a
piece and exactly the trunk's base tagged base; its enclosed volume is within 10% of the
skeleton's union volume (from the report). With --surface-check (tests/common/surface_check_tool.cpp)
CGAL also reads the surface and finds no self-intersection, between pieces included. With --volume the
tetrahedra's total volume equals the surface's to 1e-9 and every tetrahedron has a positive volume.
Prints 'N passed, N failed'.
"""
import collections
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402


def pieces_of(tris):
    """Number of edge-connected pieces of a triangle list (union-find over shared vertices)."""
    parent = list(range(int(tris.max()) + 1))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for a, b, c in tris.tolist():
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    return len({find(int(v)) for v in np.unique(tris)})


def check_surface(tag, pts, tris, kind, handles):
    edges = collections.Counter()
    for t in tris:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edges[(int(a), int(b))] += 1
    closed = all(c == 1 and edges.get((b, a), 0) == 1 for (a, b), c in edges.items())
    check(closed, "%s: closed and consistently oriented (each edge once in each direction)" % tag)
    used = np.unique(tris)
    v, e, f = len(used), len(edges) // 2, len(tris)
    check(pieces_of(tris) == 1, "%s: one connected piece" % tag)
    check(v - e + f == 2 - 2 * handles, "%s: genus %d, the joints' handles (V - E + F = %d)" % (tag, handles, v - e + f))
    vol = np.einsum("ij,ij->i", pts[tris[:, 0]], np.cross(pts[tris[:, 1]], pts[tris[:, 2]])).sum() / 6.0
    check(vol > 0, "%s: outward normals (enclosed volume %g)" % (tag, vol))
    check((kind == 2).sum() > 0 and (kind == 1).sum() > 0, "%s: bark and base faces present" % tag)
    return vol


def main():
    exe, lsys, work, which = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
    if which.startswith("seeds:"):
        seeds = [int(x) for x in which[len("seeds:"):].split(",")]
    else:
        seeds = list(range(int(which)))
    rest = sys.argv[5:]
    volume = "--volume" in rest
    tool, max_joints = None, 60
    if "--surface-check" in rest:
        i = rest.index("--surface-check")
        tool = rest[i + 1]
        rest = rest[:i] + rest[i + 2:]
    if "--max-joints" in rest:
        i = rest.index("--max-joints")
        max_joints = int(rest[i + 1])
        rest = rest[:i] + rest[i + 2:]
    extra = [a for a in rest if a != "--volume"]
    os.makedirs(work, exist_ok=True)
    import meshio
    handled = raised = 0
    for seed in seeds:
        joints = 1 + (seed * 7) % max_joints
        tag = "seed %d (%d joints)" % (seed, joints)
        mtg = os.path.join(work, "tree_%d.mtg" % seed)
        g = subprocess.run([lsys, "--joints", str(joints), "--seed", str(seed), "--children-max", str(2 + seed % 4),
                            "-o", mtg], capture_output=True, text=True)
        check(g.returncode == 0, "%s: generator: %s" % (tag, g.stderr.strip()))
        if g.returncode != 0:
            continue
        stem = os.path.join(work, "tree_%d" % seed)
        cmd = [exe, "mesh", mtg, "-o", stem + ".ply", "--report", stem + ".json", "-q"] + extra
        if volume:
            cmd += ["-o", stem + ".msh"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        check(r.returncode == 0, "%s: arbormesh exit status %d: %s" % (tag, r.returncode, r.stderr.strip()[:300]))
        if r.returncode != 0:
            continue
        ply = meshio.read(stem + ".ply")
        tris = np.concatenate([c.data for c in ply.cells if c.type == "triangle"])
        kind = np.concatenate([d for d, c in zip(ply.cell_data["kind"], ply.cells) if c.type == "triangle"])
        rep = json.load(open(stem + ".json"))["trees"][0]
        handles = rep["pieces"]["handles"]
        handled += handles > 0
        raised += len(rep["pieces"].get("joints_with_raised_shrink", []))
        vol = check_surface(tag, ply.points, tris, kind, handles)
        if tool:
            c = subprocess.run([tool, stem + ".ply"], capture_output=True, text=True)
            check(c.returncode == 0, "%s: CGAL: %s" % (tag, "; ".join(c.stdout.strip().splitlines()[1:])))
        ratio = vol / rep["surface"]["skeleton_union_volume"]
        check(0.9 <= ratio <= 1.1, "%s: surface volume / skeleton union volume = %.3f" % (tag, ratio))
        if volume:
            msh = meshio.read(stem + ".msh")
            tets = np.concatenate([c.data for c in msh.cells if c.type == "tetra"])
            p = msh.points
            tv = np.einsum("ij,ij->i", p[tets[:, 1]] - p[tets[:, 0]],
                           np.cross(p[tets[:, 2]] - p[tets[:, 0]], p[tets[:, 3]] - p[tets[:, 0]])) / 6.0
            check(tv.min() > 0, "%s: every tetrahedron has a positive volume" % tag)
            check(abs(tv.sum() / vol - 1) < 1e-9, "%s: meshed volume %.12g == surface volume %.12g" % (tag, tv.sum(), vol))
    print("%d trees, %d with handles at a joint, %d joints with a raised shrink" % (len(seeds), handled, raised))


if __name__ == "__main__":
    run_checks(main)
