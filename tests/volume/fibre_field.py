#!/usr/bin/python3
"""The wood fibre of every element follows the skeleton (issue 27), measured from the written files.

usage: fibre_field.py ARBORMESH LSYSTEM WORKDIR [--real FILE]... [--lsystem-joints N:SEED]...
                      [--seeds S1,S2,... [--max-joints N (20)]]

For each tree (real files, L-system trees of N joints and seed SEED, and the synthetic trees of
tests/volume/synthetic_trees.py for the listed seeds), meshes it to .vtu and measures, with
meshio and numpy only, the share of the meshed volume whose element fibre (cell data `fibre`)
is within 15 and 30 degrees of the skeleton segment nearest to the element's centroid
(directions compared up to sign). The skeleton is the input's own, read from `arbormesh convert
INPUT -o skeleton.swc` (not regularized), so the check does not lean on the code it checks; a
centroid equally near several segments (beyond the vertex of a bend) may follow any of them.
Required: at least 95% of the volume within 15 degrees overall and 90% in the joints, on every
tree. The same figures for one fibre per piece (each piece's representative direction, from the
.parts.json sidecar: what the files carried before issue 27) are printed beside them; a field
that were one direction per piece fails the check on the real tree and the 100-joint tree.
Prints 'N passed, N failed'.
"""
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks  # noqa: E402

KINDS = ("trunk", "branch", "joint")


def read_swc_segments(path):
    """(A, B): the input skeleton's segments, parent to child, from an SWC file."""
    nodes, parent = {}, {}
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            v = s.split()
            i = int(v[0])
            nodes[i] = (float(v[2]), float(v[3]), float(v[4]))
            parent[i] = int(v[6])
    a = [nodes[p] for i, p in parent.items() if p in nodes]
    b = [nodes[i] for i, p in parent.items() if p in nodes]
    return np.array(a, float), np.array(b, float)


def segment_distances(c, a, b):
    """|c_i - segment_j| for points c (n, 3) and segments a->b (m, 3): an (n, m) array."""
    d = b - a
    len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    t = np.clip(np.einsum("nmk,mk->nm", c[:, None, :] - a[None, :, :], d) / len2, 0.0, 1.0)
    p = a[None, :, :] + t[:, :, None] * d[None, :, :]
    return np.linalg.norm(c[:, None, :] - p, axis=2)


def nearest_alignment(c, fields, a, b):
    """For each point c_i and each field f (an (n, 3) array of directions): |cos| of the angle
    between f_i and the segment nearest to c_i, the best of the segments equally near (to 1e-9:
    beyond a bend's vertex, points are as near to both of its segments). Exact: points are
    bucketed in cubes, and for each cube only the segments that can be nearest to one of its
    points (distance to the cube's centre within the nearest such distance plus the cube's
    diagonal) are measured."""
    d = b - a
    u = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    units = [f / np.linalg.norm(f, axis=1)[:, None] for f in fields]
    lo, hi = c.min(axis=0), c.max(axis=0)
    h = max((hi - lo).max() / 40.0, 1e-12)
    tol = 1e-9 * max((hi - lo).max(), 1e-12)
    cell = np.floor((c - lo) / h).astype(np.int64)
    key = (cell[:, 0] * 100003 + cell[:, 1]) * 100003 + cell[:, 2]
    order = np.argsort(key, kind="stable")
    bounds = np.flatnonzero(np.diff(key[order])) + 1
    out = [np.empty(len(c)) for _ in fields]
    diag = h * np.sqrt(3.0)
    for idx in np.split(order, bounds):
        centre = lo + (cell[idx[0]] + 0.5) * h
        coarse = segment_distances(centre[None, :], a, b)[0]
        cand = np.flatnonzero(coarse <= coarse.min() + diag)
        for chunk in np.array_split(idx, max(1, len(idx) * len(cand) // 2000000 + 1)):
            dist = segment_distances(c[chunk], a[cand], b[cand])
            tie = dist <= dist.min(axis=1)[:, None] + tol
            for f, o in zip(units, out):
                cos = np.abs(f[chunk] @ u[cand].T)
                o[chunk] = np.where(tie, cos, -1.0).max(axis=1)
    return out


def shares(cos, volume, kind):
    """Per kind and overall: (volume, share within 15 degrees, share within 30 degrees)."""
    out = {}
    for name, mask in [(k, kind == i) for i, k in enumerate(KINDS)] + [("all", np.ones(len(kind), bool))]:
        v = volume[mask].sum()
        if v <= 0:
            continue
        out[name] = (v, volume[mask & (cos >= np.cos(np.radians(15)))].sum() / v,
                     volume[mask & (cos >= np.cos(np.radians(30)))].sum() / v)
    return out


def measure(exe, inp, work, stem, extra=()):
    """Meshes INPUT and returns (field shares, per-piece shares, report figures, seconds)."""
    import meshio
    base = os.path.join(work, stem)
    r = subprocess.run([exe, "convert", inp, "-o", base + "_skeleton.swc"], capture_output=True, text=True)
    check(r.returncode == 0, "%s: arbormesh convert: %s" % (stem, r.stderr.strip()[:300]))
    if r.returncode != 0:
        return None
    t0 = time.time()
    r = subprocess.run([exe, "mesh", inp, "-o", base + ".vtu", "--report", base + ".json", "-q"] + list(extra),
                       capture_output=True, text=True)
    seconds = time.time() - t0
    check(r.returncode == 0, "%s: arbormesh mesh exit status %d: %s" % (stem, r.returncode, r.stderr.strip()[:300]))
    if r.returncode != 0:
        return None
    a, b = read_swc_segments(base + "_skeleton.swc")
    vtu = meshio.read(base + ".vtu")
    blocks = [i for i, cb in enumerate(vtu.cells) if cb.type == "tetra"]
    tets = np.concatenate([vtu.cells[i].data for i in blocks])
    fibre = np.concatenate([vtu.cell_data["fibre"][i] for i in blocks])
    kind = np.concatenate([vtu.cell_data["part_kind"][i] for i in blocks]).ravel()
    part = np.concatenate([vtu.cell_data["part_id"][i] for i in blocks]).ravel()
    p = vtu.points[tets]
    volume = np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6.0
    centroid = p.mean(axis=1)
    check(np.allclose(np.linalg.norm(fibre, axis=1), 1.0, atol=1e-12), "%s: element fibres are unit vectors" % stem)
    sidecar = json.load(open(base + ".parts.json"))
    check("element_fibre" in sidecar, "%s: the sidecar says that elements carry their own fibre" % stem)
    piece_fibre = np.array([pc["fibre"] for pc in sidecar["pieces"]], float)
    report = json.load(open(base + ".json"))["trees"][0].get("fibre")
    check(report is not None and all(k in report for k in ("joint", "all")), "%s: the report has the fibre figures" % stem)
    field, per_piece = nearest_alignment(centroid, [fibre, piece_fibre[part]], a, b)
    return shares(field, volume, kind), shares(per_piece, volume, kind), report, seconds


def line(name, s):
    return "%s %s" % (name, ", ".join("%s %.1f%%/%.1f%%" % (k, 100 * v[1], 100 * v[2]) for k, v in s.items()))


def judge(stem, field, per_piece, report, seconds, totals):
    print("%s (%.1f s): within 15/30 degrees of the input skeleton by volume" % (stem, seconds))
    print("  element field: " + line("", field))
    print("  one per piece: " + line("", per_piece))
    if report:
        print("  report (regularized skeleton): " + ", ".join(
            "%s %.1f%%" % (k, 100 * report[k]["volume_share_within_15deg"]) for k in report if report[k]["volume"] > 0))
    check(field["all"][1] >= 0.95, "%s: %.1f%% of the volume within 15 degrees (>= 95%%)" % (stem, 100 * field["all"][1]))
    if "joint" in field:
        check(field["joint"][1] >= 0.90, "%s: joints %.1f%% within 15 degrees (>= 90%%)" % (stem, 100 * field["joint"][1]))
    for name, s in (("field", field), ("piece", per_piece)):
        for k, v in s.items():
            t = totals.setdefault((name, k), [0.0, 0.0, 0.0])
            t[0] += v[0]
            t[1] += v[0] * v[1]
            t[2] += v[0] * v[2]


def main():
    exe, lsys, work = sys.argv[1:4]
    args = sys.argv[4:]
    reals, lsystems, seeds, max_joints = [], [], [], 20
    while args:
        opt, val = args[0], args[1]
        args = args[2:]
        if opt == "--real":
            reals.append(val)
        elif opt == "--lsystem-joints":
            n, seed = val.split(":")
            lsystems.append((int(n), int(seed)))
        elif opt == "--seeds":
            seeds = [int(x) for x in val.split(",")]
        elif opt == "--max-joints":
            max_joints = int(val)
        else:
            raise ValueError("unknown option " + opt)
    os.makedirs(work, exist_ok=True)
    totals = {}
    failing_per_piece = []
    for path in reals:
        if not os.path.exists(path):
            print("SKIPPED (this file): %s not found" % path)
            continue
        stem = os.path.splitext(os.path.basename(path))[0]
        got = measure(exe, path, work, stem)
        if got:
            judge(stem, *got, totals)
            failing_per_piece.append(got[1]["all"][1] < 0.95 or got[1].get("joint", (0, 1))[1] < 0.90)
    trees = [("lsystem_%d_joints_seed_%d" % (n, s), ["--joints", str(n), "--seed", str(s)]) for n, s in lsystems]
    trees += [("synthetic_seed_%d" % s, ["--joints", str(1 + (s * 7) % max_joints), "--seed", str(s),
                                         "--children-max", str(2 + s % 4)]) for s in seeds]
    for stem, gen in trees:
        mtg = os.path.join(work, stem + ".mtg")
        g = subprocess.run([lsys] + gen + ["-o", mtg], capture_output=True, text=True)
        check(g.returncode == 0, "%s: generator: %s" % (stem, g.stderr.strip()))
        if g.returncode != 0:
            continue
        got = measure(exe, mtg, work, stem)
        if got:
            judge(stem, *got, totals)
            if stem.startswith("lsystem_"):
                failing_per_piece.append(got[1]["all"][1] < 0.95 or got[1].get("joint", (0, 1))[1] < 0.90)
    for name in ("field", "piece"):
        parts = ["%s %.1f%%/%.1f%%" % (k, 100 * t[1] / t[0], 100 * t[2] / t[0])
                 for (n, k), t in sorted(totals.items()) if n == name and t[0] > 0]
        print("all trees, %s: %s" % ("element field" if name == "field" else "one per piece", ", ".join(parts)))
    # The check has teeth: one fibre per piece fails it on the real and the large synthetic trees.
    if failing_per_piece:
        check(all(failing_per_piece), "one fibre per piece would fail the check on each real and 100-joint tree")


if __name__ == "__main__":
    run_checks(main)
