#!/usr/bin/python3
"""The arbormesh Python package against the command line, for one input and options:

usage: test_package.py ARBORMESH PYTHONPATH INPUT WORKDIR [option=value ...]

read -> mesh -> write gives the same bytes as `arbormesh mesh` for .msh, .vtu, .inp and the
parts sidecar; to_meshio() gives what meshio reads from that .msh (blocks, points, cell data,
field data); the numpy arrays agree with the mesh (every element tagged, fibres unit, boundary
faces on tetrahedra); errors raise the package's exceptions with the file and line; a failed
write leaves nothing behind. Judged by its exit code: 1 when a check failed or none ran.
"""
import filecmp
import json
import os
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402

exe, pythonpath, inp, work = sys.argv[1:5]
options = dict(a.split("=", 1) for a in sys.argv[5:])
sys.path.insert(0, pythonpath)
import arbormesh  # noqa: E402
import meshio  # noqa: E402


def cli_flags(opts):
    flags = []
    for k, v in opts.items():
        flags += ["--" + k.replace("_", "-"), v]
    return flags


def typed(opts):
    out = {}
    for k, v in opts.items():
        try:
            out[k] = int(v)
        except ValueError:
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
    return out


def main():
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work, exist_ok=True)
    cli = os.path.join(work, "cli")
    py = os.path.join(work, "py")
    os.makedirs(cli, exist_ok=True)
    os.makedirs(py, exist_ok=True)
    formats = (".msh", ".vtu", ".inp")
    r = subprocess.run([exe, "mesh", inp, "-q"] + sum((["-o", os.path.join(cli, "t" + e)] for e in formats), [])
                       + cli_flags(options), capture_output=True, text=True)
    check(r.returncode == 0, "arbormesh mesh exits 0: " + r.stderr[-500:])

    trees = arbormesh.read(inp)
    check(len(trees) == 1, "one tree read")
    tree = trees[0]
    n = len(tree)
    check(tree.positions.shape == (n, 3) and tree.radii.shape == (n,) and tree.parents.shape == (n,),
          "tree arrays have one row per node")
    check(int((tree.parents < 0).sum()) == 1 and tree.parents[tree.root] == -1, "one root")
    check(bool((tree.radii > 0).all()), "radii positive")

    result = arbormesh.mesh(tree, **typed(options))
    result.write(*[os.path.join(py, "t" + e) for e in formats])
    for name in ["t" + e for e in formats]:
        a, b = os.path.join(cli, name), os.path.join(py, name)
        check(os.path.exists(b) and filecmp.cmp(a, b, shallow=False), name + ": the package writes the CLI's bytes")
    # The sidecar: the same document, but for the provenance the command line records (its
    # version and the effective configuration of its options, which a library call has not got).
    cli_side = json.load(open(os.path.join(cli, "t.parts.json")))
    py_side = json.load(open(os.path.join(py, "t.parts.json")))
    check("arbormesh_version" in cli_side and "configuration" in cli_side,
          "the CLI's sidecar records its version and configuration")
    for key in ("arbormesh_version", "configuration"):
        cli_side.pop(key, None)
    check(cli_side == py_side, "t.parts.json: the package writes the CLI's sidecar (but for the CLI's provenance)")
    check(sorted(os.listdir(py)) == sorted(["t" + e for e in formats] + ["t.parts.json"]), "no temporaries left")

    # The arrays.
    pts, tets, tris = result.points, result.tetrahedra, result.triangles
    nt = len(tets)
    check(nt > 0 and tets.shape[1] == (10 if result.order == 2 else 4), "tetrahedra of the asked order")
    check(int(tets.min()) >= 0 and int(tets.max()) < len(pts), "element nodes in range")
    for name in ("part_id", "part_kind", "branch_order", "radius", "material_id"):
        check(getattr(result, name).shape == (nt,), name + ": one value per tetrahedron")
    check(result.fibre.shape == (nt, 3) and np.allclose(np.linalg.norm(result.fibre, axis=1), 1.0),
          "fibre: a unit vector per tetrahedron")
    check(set(np.unique(result.part_id)) == set(range(len(result.piece_names))), "every piece has tetrahedra")
    kinds = {arbormesh.PART_KINDS[int(k)] for k in np.unique(result.part_kind)}
    names = {nm.split("_")[0] for nm in result.piece_names}
    check(kinds == names, "part kinds %s match the piece names %s" % (kinds, names))
    check(set(np.unique(result.triangle_kind)) <= {1, 2} and 2 in set(result.triangle_kind), "bark and base faces")
    a = pts[tets[:, 1]] - pts[tets[:, 0]]
    b = pts[tets[:, 2]] - pts[tets[:, 0]]
    c = pts[tets[:, 3]] - pts[tets[:, 0]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    check(bool((vol > 0).all()), "every tetrahedron positively oriented")
    rep = result.report
    check(rep["volume"]["tetrahedra"] == nt, "report counts the tetrahedra")
    check(abs(rep["volume"]["volume"] - vol.sum()) <= 1e-9 * abs(vol.sum()), "report volume = sum of element volumes")
    check("tetrahedralize" in rep["seconds"], "report has stage times")

    # The per-element arrays against the .msh the CLI wrote (meshio's reading of it).
    ref = meshio.read(os.path.join(cli, "t.msh"))
    tet_blocks = [i for i, b in enumerate(ref.cells) if b.type.startswith("tetra")]
    ref_part = np.concatenate([ref.cell_data["part_id"][i] for i in tet_blocks]).astype(int)
    ref_fibre = np.concatenate([np.asarray(ref.cell_data["fibre"][i]).reshape(-1, 3) for i in tet_blocks])
    # The .msh lists the tetrahedra piece by piece, each piece's in mesh order.
    order = np.argsort(result.part_id, kind="stable")
    check(np.array_equal(ref_part, result.part_id[order]), "part_id per tetrahedron as in the .msh")
    check(np.allclose(ref_fibre, result.fibre[order], atol=1e-12), "fibre per tetrahedron as in the .msh")

    # to_meshio against meshio's reading of the CLI's .msh.
    mine = result.to_meshio()
    check(np.array_equal(ref.points, mine.points), "to_meshio: the .msh's points")
    check([b.type for b in ref.cells] == [b.type for b in mine.cells], "to_meshio: the .msh's blocks")
    check(all(np.array_equal(x.data, y.data) for x, y in zip(ref.cells, mine.cells)), "to_meshio: the .msh's cells")
    check(sorted(ref.cell_data) == sorted(mine.cell_data), "to_meshio: the .msh's cell data names %s" % sorted(ref.cell_data))
    for key in ref.cell_data:
        if key not in mine.cell_data:
            continue
        same = all(np.allclose(np.asarray(x, dtype=float).reshape(len(x), -1),
                               np.asarray(y, dtype=float).reshape(len(y), -1), rtol=1e-12, atol=0)
                   for x, y in zip(ref.cell_data[key], mine.cell_data[key]))
        check(same, "to_meshio: cell data %s as in the .msh" % key)
    check({k: list(v) for k, v in ref.field_data.items()} == {k: list(v) for k, v in mine.field_data.items()},
          "to_meshio: the .msh's physical names")

    # Errors.
    try:
        arbormesh.read(os.path.join(work, "absent.swc"))
        check(False, "reading a missing file raises")
    except arbormesh.InputError as e:
        check(e.file.endswith("absent.swc") and isinstance(e, ValueError), "InputError carries the file: %s" % e)
    bad = os.path.join(work, "bad.swc")
    with open(bad, "w") as f:
        f.write("1 1 0 0 0 1 -1\n2 3 0 0 x 1 1\n")
    try:
        arbormesh.read(bad)
        check(False, "a bad line raises")
    except arbormesh.InputError as e:
        check(e.line == 2, "InputError carries the line: %s" % e)
    try:
        arbormesh.mesh(tree, no_such_option=1)
        check(False, "an unknown option raises")
    except TypeError:
        check(True, "unknown option: TypeError")
    missing = os.path.join(work, "no", "such", "folder")
    try:
        result.write(os.path.join(py, "again.vtu"), os.path.join(missing, "t.msh"))
        check(False, "writing into a missing folder raises")
    except arbormesh.OutputError as e:
        check(isinstance(e, OSError) and "t.msh" in e.file, "OutputError names the file: %s" % e)
    check(not os.path.exists(os.path.join(py, "again.vtu")), "all or nothing: the other output was not written")


run_checks(main)
