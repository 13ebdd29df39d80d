#!/usr/bin/python3
"""The arbormesh Python package, step by step: read a tree, mesh it, look at it, solve it.

    PYTHONPATH=build/python examples/python/mesh_tree.py [TREE] [--workdir DIR] [--ccx ccx]

1. read the tree (an MTG here; SWC, QSM and treetools files alike) and print its size;
2. mesh it (second order, for CalculiX) and print the report's figures;
3. write tree.vtu through meshio with the cells coloured by part kind (open it in ParaView and
   colour by `part_kind`, `branch_order` or `fibre`), and tree.inp, the CalculiX model;
4. clamp the base and let the tree hang under its own weight in CalculiX (ccx), then print the
   largest deflection and the base reaction against the tree's weight.
"""
import argparse
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "build", "python"))
import arbormesh  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("tree", nargs="?", default=os.path.join(HERE, "..", "..", "tests", "data", "lsystem_5_joints_seed_4.mtg"))
    p.add_argument("--workdir", default="python_example")
    p.add_argument("--ccx", default="ccx")
    a = p.parse_args()
    os.makedirs(a.workdir, exist_ok=True)

    tree = arbormesh.read(a.tree)[0]
    print("%s: %d nodes, unit %s, %.2f high" % (tree.name, len(tree), tree.unit,
                                                np.ptp(tree.positions[:, 2])))
    result = arbormesh.mesh(tree, order=2)
    rep = result.report
    print("%d tetrahedra (10-node) in %d pieces (%s); smallest dihedral angle %.1f degrees" % (
        rep["volume"]["tetrahedra"], len(result.piece_names), ", ".join(result.piece_names),
        rep["quality"]["min_dihedral_deg"]))

    m = result.to_meshio()
    m.cell_sets = {}  # the .msh's physical groups are in the cell data already (gmsh:physical)
    m.write(os.path.join(a.workdir, "tree.vtu"))
    result.write(os.path.join(a.workdir, "tree.inp"))
    kinds = {arbormesh.PART_KINDS[k]: int((result.part_kind == k).sum()) for k in np.unique(result.part_kind)}
    print("wrote %s (cells by part kind: %s) and tree.inp" % (os.path.join(a.workdir, "tree.vtu"), kinds))

    if not shutil.which(a.ccx):
        print("CalculiX (%s) not found: skipping the solve (Debian: calculix-ccx)" % a.ccx)
        return
    deck = ("*INCLUDE, INPUT=tree.inp\n*BOUNDARY\nBASE, 1, 3, 0.\n*STEP\n*STATIC\n*DLOAD\n"
            "EALL, GRAV, 9.81, 0., 0., -1.\n*NODE PRINT, NSET=BASE, TOTALS=ONLY\nRF\n*NODE FILE\nU\n*END STEP\n")
    open(os.path.join(a.workdir, "gravity.inp"), "w").write(deck)
    r = subprocess.run([a.ccx, "-i", "gravity"], cwd=a.workdir, capture_output=True, text=True)
    if r.returncode != 0 or "*ERROR" in r.stdout:
        sys.exit("ccx failed:\n" + r.stdout[-2000:])
    # "total force (fx,fy,fz) for set BASE and time ...", then the three components.
    lines = open(os.path.join(a.workdir, "gravity.dat")).read().splitlines()
    at = next(i for i, line in enumerate(lines) if "total force" in line)
    fz = float(next(line for line in lines[at + 1:] if line.strip()).split()[2])
    # Weight from the elements' volumes and the default density.
    pts, tets = result.points, result.tetrahedra[:, :4]
    e1, e2, e3 = (pts[tets[:, k]] - pts[tets[:, 0]] for k in (1, 2, 3))
    volume = np.einsum("ij,ij->i", e1, np.cross(e2, e3)).sum() / 6.0
    density = rep["materials"][0]["density"]
    print("base reaction %.1f N against the weight %.1f N" % (fz, volume * density * 9.81))


if __name__ == "__main__":
    main()
