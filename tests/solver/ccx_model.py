"""Reading an arbormesh .inp deck back, and running CalculiX on decks that *INCLUDE it.

Shared by the solver checks (solver_check.py). Only numpy is needed.
"""
import os
import re
import subprocess

import numpy as np

# CalculiX tetrahedron faces (1-based corner numbers S1 (1,2,3), S2 (1,4,2), S3 (2,4,3),
# S4 (3,4,1)) as 0-based node positions in a C3D10 connectivity: 3 corners, then the mid-edge
# nodes of edges (c0,c1) (c1,c2) (c2,c0). C3D10 mid-edge order: 4:(0,1) 5:(1,2) 6:(2,0)
# 7:(0,3) 8:(1,3) 9:(2,3).
FACE10 = {1: (0, 1, 2, 4, 5, 6), 2: (0, 3, 1, 7, 8, 4), 3: (1, 3, 2, 8, 9, 5), 4: (2, 3, 0, 9, 7, 6)}
OPPOSITE = {1: 3, 2: 2, 3: 0, 4: 1}


class InpMesh:
    """Nodes, elements, element sets, node sets and element-face surfaces of a .inp file."""

    def __init__(self, path):
        self.node_ids = []
        coords = []
        self.elements = {}  # id -> list of node ids
        self.elsets = {}
        self.nsets = {}
        self.surfaces = {}  # name -> list of (element, face)
        self.element_type = None
        mode, name, generate = None, None, False
        with open(path) as f:
            for line in f:
                if line.startswith("**"):
                    continue
                s = line.strip()
                if not s:
                    continue
                if s.startswith("*"):
                    kw = [p.strip() for p in s.split(",")]
                    key = kw[0].upper()
                    params = {}
                    for p in kw[1:]:
                        if "=" in p:
                            k, v = p.split("=", 1)
                            params[k.strip().upper()] = v.strip()
                        else:
                            params[p.strip().upper()] = True
                    generate = "GENERATE" in params
                    mode = None
                    if key == "*NODE":
                        mode = "node"
                    elif key == "*ELEMENT":
                        mode, name = "element", params.get("ELSET")
                        self.element_type = params["TYPE"]
                        if name:
                            self.elsets.setdefault(name.upper(), [])
                    elif key == "*ELSET":
                        mode, name = "elset", params["ELSET"].upper()
                        self.elsets.setdefault(name, [])
                    elif key == "*NSET":
                        mode, name = "nset", params["NSET"].upper()
                        self.nsets.setdefault(name, [])
                    elif key == "*SURFACE":
                        mode, name = "surface", params["NAME"].upper()
                        self.surfaces.setdefault(name, [])
                    continue
                fields = [p.strip() for p in s.split(",") if p.strip()]
                if mode == "node":
                    self.node_ids.append(int(fields[0]))
                    coords.append([float(x) for x in fields[1:4]])
                elif mode == "element":
                    e = int(fields[0])
                    self.elements[e] = [int(x) for x in fields[1:]]
                    if name:
                        self.elsets[name.upper()].append(e)
                elif mode in ("elset", "nset"):
                    target = self.elsets if mode == "elset" else self.nsets
                    if generate:
                        a, b, c = (int(x) for x in fields[:3])
                        target[name].extend(range(a, b + 1, c))
                    else:
                        target[name].extend(int(x) for x in fields)
                elif mode == "surface":
                    self.surfaces[name].append((int(fields[0]), int(fields[1][1:])))
        self.xyz = np.array(coords)
        self.index = {n: i for i, n in enumerate(self.node_ids)}

    def points(self, node_ids):
        return self.xyz[[self.index[n] for n in node_ids]]

    def face_nodes(self, element, face):
        conn = self.elements[element]
        return [conn[k] for k in FACE10[face]]

    def face_force_vectors(self, faces):
        """For each (element, face): the integral of the outward normal over the (quadratic)
        face, a 3-vector (area times unit normal for a flat face)."""
        # 3-point rule, exact for the degree-2 integrand of a quadratic triangle.
        pts = [(1 / 6, 1 / 6), (2 / 3, 1 / 6), (1 / 6, 2 / 3)]
        out = []
        for e, f in faces:
            conn = self.elements[e]
            x = self.points(self.face_nodes(e, f))
            total = np.zeros(3)
            for (u, v) in pts:
                w = 1 - u - v
                # 6-node triangle on corners (0,1,2) = (w,u,v); mids 3:(0,1) 4:(1,2) 5:(2,0)
                du = np.array([-(4 * w - 1), 4 * u - 1, 0, 4 * (w - u), 4 * v, -4 * v])
                dv = np.array([-(4 * w - 1), 0, 4 * v - 1, -4 * u, 4 * u, 4 * (w - v)])
                total += np.cross(du @ x, dv @ x) / 6.0
            # Outward: away from the element's corner that is not on the face.
            c = self.points([conn[OPPOSITE[f]]])[0]
            if np.dot(total, x[:3].mean(axis=0) - c) < 0:
                total = -total
            out.append(total)
        return np.array(out)

    def volume(self, elements=None):
        """Volume of C3D10 elements, with a degree-3 rule (exact for their Jacobian)."""
        rule = [((0.25, 0.25, 0.25), -0.8)] + [(p, 0.45) for p in
                ((1 / 6, 1 / 6, 1 / 6), (0.5, 1 / 6, 1 / 6), (1 / 6, 0.5, 1 / 6), (1 / 6, 1 / 6, 0.5))]
        ids = list(self.elements) if elements is None else elements
        conn = np.array([[self.index[n] for n in self.elements[e]] for e in ids])
        x = self.xyz[conn]  # (n, 10, 3)
        total = 0.0
        for (a, b, c), w in rule:
            l = [1 - a - b - c, a, b, c]
            edges = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
            grad = np.zeros((10, 3))
            for k in range(3):
                dl = [-1.0] + [1.0 if j == k else 0.0 for j in range(3)]
                for i in range(4):
                    grad[i, k] = (4 * l[i] - 1) * dl[i]
                for m, (i, j) in enumerate(edges):
                    grad[4 + m, k] = 4 * (dl[i] * l[j] + l[i] * dl[j])
            jac = np.einsum("nik,ij->nkj", x, grad)
            total += w * np.linalg.det(jac).sum() / 6.0
        return total


def run_ccx(ccx, workdir, job, deck):
    """Writes JOB.inp, runs ccx, returns the text of JOB.dat; raises on a failed run."""
    path = os.path.join(workdir, job + ".inp")
    with open(path, "w") as f:
        f.write(deck)
    env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_STIFFNESS="1", CCX_NPROC_EQUATION_SOLVER="1")
    r = subprocess.run([ccx, "-i", job], cwd=workdir, capture_output=True, text=True, env=env)
    log = r.stdout + r.stderr
    with open(os.path.join(workdir, job + ".log"), "w") as f:
        f.write(log)
    if r.returncode != 0 or "*ERROR" in log:
        errors = [l for l in log.splitlines() if "ERROR" in l]
        raise RuntimeError("ccx failed on %s (status %d): %s" % (job, r.returncode, "; ".join(errors[:5]) or log[-500:]))
    # The decks hold only what CalculiX reads: a warning (a card it cannot interpret, an unknown
    # parameter) is a failure too.
    warnings = [l.strip() for l in log.splitlines() if "*WARNING" in l]
    if warnings:
        raise RuntimeError("ccx warned on %s: %s" % (job, "; ".join(warnings[:5])))
    with open(os.path.join(workdir, job + ".dat")) as f:
        return f.read(), log


def dat_blocks(dat):
    """The blocks of a .dat file: list of (title line, rows of numbers)."""
    blocks, title, rows = [], None, []
    for line in dat.splitlines():
        s = line.strip()
        if not s:
            continue
        nums = s.split()
        try:
            vals = [float(x) for x in nums]
            if title is not None:
                rows.append(vals)
            continue
        except ValueError:
            pass
        if title is not None:
            blocks.append((title, rows))
        title, rows = s, []
    if title is not None:
        blocks.append((title, rows))
    return blocks


def nodal_values(dat, what):
    """{node: [values]} of the last block whose title starts with `what` (e.g. 'displacements')."""
    found = None
    for title, rows in dat_blocks(dat):
        if title.lower().startswith(what):
            found = rows
    if found is None:
        raise RuntimeError("no '%s' block in the .dat output" % what)
    return {int(r[0]): r[1:] for r in found}


def totals(dat, what):
    """The 3 totals of the last block titled '<what> ...' (e.g. 'total force (fx,fy,fz)')."""
    found = None
    for title, rows in dat_blocks(dat):
        if title.lower().startswith(what):
            found = rows
    if found is None:
        raise RuntimeError("no total '%s' block in the .dat output" % what)
    return np.array(found[0][:3])


def frequencies(dat):
    """Eigenfrequencies in cycles/time from the 'E I G E N V A L U E   O U T P U T' table."""
    out = []
    lines = dat.splitlines()
    for i, line in enumerate(lines):
        if "E I G E N V A L U E   O U T P U T" in line:
            for l in lines[i + 1:]:
                parts = l.split()
                # MODE, EIGENVALUE, RAD/TIME, CYCLES/TIME[, IMAGINARY PART]
                if len(parts) in (4, 5) and parts[0].isdigit():
                    out.append(float(parts[3]))
                elif out and "P A R T I C I P A T I O N" in l:
                    break
            break
    return out
