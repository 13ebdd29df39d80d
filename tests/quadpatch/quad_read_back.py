#!/usr/bin/python3
"""The all-quad surface (arbormesh mesh --quads) read back by independent readers: meshio for
.obj .ply .vtu .msh, gmsh's own reader for the .msh physical names. Every cell a quad, the
counts of the JSON report, a closed oriented surface for a whole bare trunk (its base and tip
cap), piece ids naming the triangle surface's pieces, and a clear error for a format the quads
are not written in.

usage: quad_read_back.py ARBORMESH TRUNK.swc TREE.mtg WORKDIR"""
import collections
import json
import os
import subprocess
import sys

import gmsh
import meshio


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def edges_closed_and_oriented(quads):
    directed = collections.Counter()
    for q in quads:
        for k in range(4):
            directed[(int(q[k]), int(q[(k + 1) % 4]))] += 1
    bad = sum(1 for (a, b), n in directed.items() if n != 1 or directed.get((b, a), 0) != 1)
    return bad == 0


def check(arbormesh, source, work, extra, closed, names):
    os.makedirs(work, exist_ok=True)
    outs = [os.path.join(work, "q." + e) for e in ("obj", "ply", "vtu", "msh")]
    report = os.path.join(work, "report.json")
    r = run([arbormesh, "mesh", source, "--quads", "-q", "--report", report] + extra + sum((["-o", o] for o in outs), []))
    assert r.returncode == 0, r.stderr
    q = json.load(open(report))["trees"][0]["quads"]
    assert q["closed"] == closed, q
    assert q["inverted"] == 0 and q["min_scaled_jacobian"] > 0.1, q
    for path in outs:
        m = meshio.read(path)
        assert all(c.type == "quad" for c in m.cells), (path, [c.type for c in m.cells])
        total = sum(len(c.data) for c in m.cells)
        assert total == q["quads"], (path, total, q["quads"])
        assert len(m.points) == q["vertices"], (path, len(m.points), q["vertices"])
        if closed:
            allq = [row for c in m.cells for row in c.data]
            assert edges_closed_and_oriented(allq), path
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(outs[3])
    physical = sorted(gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups())
    types, tags, _ = gmsh.model.mesh.getElements(2)
    gmsh.finalize()
    assert list(types) == [3], types  # 4-node quadrangles only
    assert sum(len(t) for t in tags) == q["quads"]
    assert physical == sorted(names), (physical, names)
    print(source, extra, "ok:", q["quads"], "quads, min scaled Jacobian", q["min_scaled_jacobian"])


def main():
    arbormesh, trunk, tree, work = sys.argv[1:5]
    check(arbormesh, trunk, os.path.join(work, "trunk"), [], True, ["trunk_0", "base"])
    # The tubes of a tree with joints (open at the joints' rings), until the joints' patches land.
    r = run([arbormesh, "mesh", tree, "--parts", "branches", "--quads", "-q", "-o", os.path.join(work, "b.msh"),
             "--report", os.path.join(work, "b.json")])
    assert r.returncode == 0, r.stderr
    pieces = json.load(open(os.path.join(work, "b.json")))["trees"][0]["pieces"]
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(os.path.join(work, "b.msh"))
    physical = [gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()]
    gmsh.finalize()
    assert "base" in physical and "trunk_0" in physical, physical
    assert len(physical) == pieces["branches"] + 1, (physical, pieces)
    # A format the quads are not written in: exit 1, the file named, nothing written.
    bad = os.path.join(work, "q.stl")
    r = run([arbormesh, "mesh", trunk, "--quads", "-o", bad])
    assert r.returncode == 1 and "q.stl" in r.stderr and ".obj, .ply, .vtu or .msh" in r.stderr, r.stderr
    assert not os.path.exists(bad)
    print("ok")


if __name__ == "__main__":
    main()
