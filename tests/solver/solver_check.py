#!/usr/bin/python3
"""CalculiX checks of arbormesh's solver export (.inp, --order 2, --materials).

usage: solver_check.py ARBORMESH CCX WORKDIR CASE [INPUT [extra arbormesh mesh options]]

CASE:
  trunk_static     straight 5 m x 0.15 m trunk, isotropic, clamped at BASE: tip deflection under
                   a tip load and under (lateral) self-weight within 3% of Euler-Bernoulli
  trunk_frequency  the same: first bending frequency within 3% of the cantilever formula
  trunk_orthotropic  the default green wood (L along the trunk, from the per-element frames):
                   tip deflection within 3% of Timoshenko with E_L and the L-R/L-T shear moduli
  rules            material rule files: assignment, and exit 1 with clear messages for bad ones
  tree_loads       INPUT (a tree with joints; "Y" for a generated Y-shaped tree) under self-weight plus a lateral pressure on the
                   windward BARK faces: the job converges, displacements are finite, the base
                   reaction balances the applied loads (computed here from the geometry) to 0.5%
Prints 'N passed, N failed'; 'SKIPPED: ...' when ccx is absent.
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


E, NU, RHO, G = 1.0e10, 0.3, 1000.0, 9.81
LENGTH, RADIUS = 5.0, 0.15


def mesh(exe, inp, work, stem, extra):
    out = os.path.join(work, stem + ".inp")
    cmd = [exe, "mesh", inp, "-o", out, "--report", os.path.join(work, stem + ".json"), "-q"] + extra
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("arbormesh failed (%d): %s" % (r.returncode, r.stderr.strip()))
    print("meshed %s in %.1f s: %s" % (os.path.basename(inp), time.time() - t0, " ".join(extra)))
    return out, json.load(open(os.path.join(work, stem + ".json")))


def write_iso_rules(work):
    path = os.path.join(work, "isotropic.json")
    with open(path, "w") as f:
        json.dump({"materials": [{"name": "iso", "E": E, "nu": NU, "density": RHO}], "default": "iso"}, f)
    return path


def tip_faces(m):
    """BARK faces of the flat tip (all nodes at z = LENGTH) and their consistent load weights:
    a uniform traction on a 6-node triangle loads only its mid-edge nodes, a third each."""
    weights = {}
    for e, f in m.surfaces["BARK"]:
        nodes = m.face_nodes(e, f)
        z = m.points(nodes)[:, 2]
        if np.all(np.abs(z[:3] - LENGTH) < 1e-9):
            area = np.linalg.norm(m.face_force_vectors([(e, f)])[0])
            for n in nodes[3:]:
                weights[n] = weights.get(n, 0.0) + area / 3.0
    return weights


def trunk_deck(mesh_file, extra_sets, step):
    return ("*INCLUDE, INPUT=%s\n%s*BOUNDARY\nBASE, 1, 3, 0.\n*STEP\n%s*END STEP\n"
            % (os.path.basename(mesh_file), extra_sets, step))


def tip_set(weights):
    ids = sorted(weights)
    lines = "".join(", ".join(str(i) for i in ids[k:k + 16]) + "\n" for k in range(0, len(ids), 16))
    return "*NSET, NSET=TIP\n" + lines


def tip_deflection(dat, weights):
    u = ccx_model.nodal_values(dat, "displacements")
    w = sum(weights.values())
    return sum(weights[n] * u[n][0] for n in weights) / w


def case_trunk_static(exe, ccx, work, inp):
    rules = write_iso_rules(work)
    mesh_file, rep = mesh(exe, inp, work, "trunk", ["--order", "2", "--materials", rules, "--tip-cap-height", "0"])
    m = ccx_model.InpMesh(mesh_file)
    check(m.element_type == "C3D10", "the deck has C3D10 elements")
    weights = tip_faces(m)
    area_tip = sum(weights.values())
    # Second-order nodes of the tube's faces lie on the tube (radius r about the axis).
    off = []
    for e, f in m.surfaces["BARK"]:
        x = m.points(m.face_nodes(e, f))
        r = np.hypot(x[:, 0], x[:, 1])
        if np.all(np.abs(r[:3] - RADIUS) < 1e-9 * RADIUS):
            off.append(np.abs(r[3:] - RADIUS).max())
    check(len(off) > 100 and max(off) < 1e-9 * RADIUS,
          "mid-edge nodes of %d tube faces lie on the tube (max off %.2e m; a straight edge: %.2e m)"
          % (len(off), max(off) if off else float("nan"), RADIUS * (1 - math.cos(math.pi / 24))))
    inertia = math.pi * RADIUS ** 4 / 4
    area = math.pi * RADIUS ** 2
    # Tip load P along x, spread as a uniform traction over the tip face.
    p = 1000.0
    cload = "".join("%d, 1, %.17g\n" % (n, p * w / area_tip) for n, w in sorted(weights.items()))
    t0 = time.time()
    dat, _ = ccx_model.run_ccx(ccx, work, "tip_load", trunk_deck(
        mesh_file, tip_set(weights), "*STATIC\n*CLOAD\n" + cload + "*NODE PRINT, NSET=TIP\nU\n"
        "*NODE PRINT, NSET=BASE, TOTALS=ONLY\nRF\n"))
    t_tip = time.time() - t0
    d = tip_deflection(dat, weights)
    eb = p * LENGTH ** 3 / (3 * E * inertia)
    err = d / eb - 1
    print("tip load: ccx %.6e m, Euler-Bernoulli %.6e m, error %+.2f%% (ccx %.1f s)" % (d, eb, 100 * err, t_tip))
    check(abs(err) < 0.03, "tip deflection under a tip load within 3%% of Euler-Bernoulli (%+.2f%%)" % (100 * err))
    rf = ccx_model.totals(dat, "total force")
    check(abs(rf[0] + p) < 1e-3 * p, "base reaction %.3f N balances the tip load %.1f N" % (rf[0], p))
    # Self-weight, turned sideways (gravity along x) so that it bends the cantilever.
    t0 = time.time()
    dat, _ = ccx_model.run_ccx(ccx, work, "self_weight", trunk_deck(
        mesh_file, tip_set(weights), "*STATIC\n*DLOAD\nEALL, GRAV, %.17g, 1., 0., 0.\n*NODE PRINT, NSET=TIP\nU\n"
        "*NODE PRINT, NSET=BASE, TOTALS=ONLY\nRF\n" % G))
    t_sw = time.time() - t0
    d = tip_deflection(dat, weights)
    q = RHO * area * G
    eb = q * LENGTH ** 4 / (8 * E * inertia)
    err = d / eb - 1
    print("self-weight: ccx %.6e m, Euler-Bernoulli %.6e m, error %+.2f%% (ccx %.1f s)" % (d, eb, 100 * err, t_sw))
    check(abs(err) < 0.03, "tip deflection under self-weight within 3%% of Euler-Bernoulli (%+.2f%%)" % (100 * err))
    rf = ccx_model.totals(dat, "total force")
    weight = RHO * G * m.volume()
    check(abs(rf[0] + weight) < 5e-3 * weight, "base reaction %.2f N balances the weight %.2f N" % (-rf[0], weight))
    # First order: CalculiX reads the C3D4 deck too (linear tetrahedra are stiffer in bending).
    lin_file, _ = mesh(exe, inp, work, "trunk_linear", ["--materials", rules, "--tip-cap-height", "0"])
    lin = ccx_model.InpMesh(lin_file)
    check(lin.element_type == "C3D4", "the first-order deck has C3D4 elements")
    dat, _ = ccx_model.run_ccx(ccx, work, "self_weight_linear", trunk_deck(
        lin_file, "", "*STATIC\n*DLOAD\nEALL, GRAV, %.17g, 1., 0., 0.\n*NODE PRINT, NSET=BASE, TOTALS=ONLY\nRF\n" % G))
    rf = ccx_model.totals(dat, "total force")
    check(rf[0] < 0 and abs(rf[0]) > 0.9 * weight, "C3D4 deck: CalculiX solves it (base reaction %.2f N)" % -rf[0])


def case_trunk_frequency(exe, ccx, work, inp):
    rules = write_iso_rules(work)
    mesh_file, rep = mesh(exe, inp, work, "trunk", ["--order", "2", "--materials", rules, "--tip-cap-height", "0"])
    t0 = time.time()
    dat, _ = ccx_model.run_ccx(ccx, work, "frequency", trunk_deck(mesh_file, "", "*FREQUENCY\n4\n"))
    f = ccx_model.frequencies(dat)
    inertia = math.pi * RADIUS ** 4 / 4
    area = math.pi * RADIUS ** 2
    ref = 1.875104 ** 2 * math.sqrt(E * inertia / (RHO * area * LENGTH ** 4)) / (2 * math.pi)
    print("frequencies (Hz): %s; cantilever formula %.4f Hz (ccx %.1f s)" % (", ".join("%.4f" % x for x in f), ref,
                                                                            time.time() - t0))
    check(len(f) >= 2, "ccx found the first eigenfrequencies")
    if len(f) >= 2:
        err = f[0] / ref - 1
        check(abs(err) < 0.03, "first bending frequency within 3%% of the cantilever formula (%+.2f%%)" % (100 * err))
        check(abs(f[1] / f[0] - 1) < 0.01, "the two first bending modes have the same frequency (round section)")


def case_trunk_orthotropic(exe, ccx, work, inp):
    mesh_file, rep = mesh(exe, inp, work, "trunk_wood", ["--order", "2", "--tip-cap-height", "0"])
    m = ccx_model.InpMesh(mesh_file)
    weights = tip_faces(m)
    area_tip = sum(weights.values())
    mat = json.load(open(os.path.join(work, "trunk_wood.json")))["trees"][0]["materials"][0]
    e_l = mat["E_L"]
    # The default material (materials.cpp): G_LR and G_LT as ratios of E_L.
    g = 0.5 * (0.085 + 0.062) * e_l
    inertia = math.pi * RADIUS ** 4 / 4
    area = math.pi * RADIUS ** 2
    p = 1000.0
    cload = "".join("%d, 1, %.17g\n" % (n, p * w / area_tip) for n, w in sorted(weights.items()))
    dat, _ = ccx_model.run_ccx(ccx, work, "tip_load_wood", trunk_deck(
        mesh_file, tip_set(weights), "*STATIC\n*CLOAD\n" + cload + "*NODE PRINT, NSET=TIP\nU\n"))
    d = tip_deflection(dat, weights)
    kappa = 6 * (1 + 0.5) / (7 + 6 * 0.5)  # circular section (Cowper), nu ~ 0.5 for wood's L-R/L-T
    ref = p * LENGTH ** 3 / (3 * e_l * inertia) + p * LENGTH / (kappa * g * area)
    err = d / ref - 1
    print("orthotropic tip load: ccx %.6e m, Timoshenko (E_L, G_LR/G_LT) %.6e m, error %+.2f%%; isotropic E_T would "
          "give %.1fx" % (d, ref, 100 * err, 1 / 0.056))
    check(abs(err) < 0.03, "orthotropic trunk: tip deflection within 3%% of the beam with E_L (%+.2f%%)" % (100 * err))


Y_TREE = """# A Y-shaped tree: a 2 m trunk forking into two 1.8 m branches (solver_check.py).
# unit: m
1 1 0 0 0 0.12 -1
2 1 0 0 1.0 0.12 1
3 1 0 0 2.0 0.11 2
4 1 0.45 0 2.8 0.08 3
5 1 0.9 0 3.6 0.07 4
6 1 -0.4 0.1 2.8 0.07 3
7 1 -0.8 0.2 3.6 0.06 6
"""


def case_tree_loads(exe, ccx, work, inp, extra):
    rules = write_iso_rules(work)
    if inp == "Y":
        inp = os.path.join(work, "y_tree.swc")
        with open(inp, "w") as f:
            f.write(Y_TREE)
    mesh_file, rep = mesh(exe, inp, work, "tree", ["--order", "2", "--materials", rules] + extra)
    pieces = rep["trees"][0]["pieces"]
    check(pieces["joints"] >= 1 and pieces["branches"] >= 3, "the tree has joints and branches: %s" % pieces)
    so = rep["trees"][0]["second_order"]
    check(so["boundary_on_surface"] > 0 and so["min_jacobian_ratio"] > 0,
          "mid-edge nodes on the joints' exact skin and the tip caps: %d (on tubes %d, interpolated %d), "
          "min Jacobian ratio %.3f" % (so["boundary_on_surface"], so["boundary_on_tube"], so["boundary_interpolated"], so["min_jacobian_ratio"]))
    m = ccx_model.InpMesh(mesh_file)
    bark = m.surfaces["BARK"]
    # Windward faces: outward normal against the wind (wind along +x).
    vec = m.face_force_vectors(bark)
    windward = [bf for bf, v in zip(bark, vec) if v[0] < 0]
    pressure = 500.0  # Pa
    applied_wind = -pressure * vec[[v[0] < 0 for v in vec]].sum(axis=0)
    weight = RHO * G * m.volume()
    applied = applied_wind + np.array([0, 0, -weight])
    dload = "".join("%d, P%d, %.17g\n" % (e, f, pressure) for e, f in windward)
    t0 = time.time()
    dat, _ = ccx_model.run_ccx(ccx, work, "tree_loads",
                               "*INCLUDE, INPUT=%s\n*BOUNDARY\nBASE, 1, 3, 0.\n*STEP\n*STATIC\n*DLOAD\n"
                               "EALL, GRAV, %.17g, 0., 0., -1.\n*DLOAD\n%s*NODE PRINT, NSET=BASE, TOTALS=ONLY\nRF\n"
                               "*NODE FILE\nU\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n"
                               % (os.path.basename(mesh_file), G, dload))
    t_run = time.time() - t0
    u = np.array(list(ccx_model.nodal_values(dat, "displacements").values()))
    umax = np.abs(u).max() if len(u) else float("nan")
    rf = ccx_model.totals(dat, "total force")
    print("tree: %d elements, %d windward faces; applied wind %s N, weight %.2f N; base reaction %s N; max |u| %.3e m "
          "(ccx %.1f s)" % (len(m.elements), len(windward), np.round(applied_wind, 3), weight, np.round(rf, 3), umax,
                            t_run))
    check(np.isfinite(u).all() and umax > 0, "displacements are finite and non-zero")
    bal = np.linalg.norm(rf + applied) / np.linalg.norm(applied)
    check(bal < 5e-3, "base reaction balances self-weight + wind to %.3f%% (< 0.5%%)" % (100 * bal))
    for k, name in ((0, "x (wind)"), (2, "z (weight)")):
        check(abs(rf[k] + applied[k]) < 5e-3 * abs(applied[k]),
              "reaction %s %.3f N == -applied %.3f N" % (name, rf[k], applied[k]))


def case_rules(exe, ccx, work, inp):
    """Material rule files: a valid one assigns by kind and radius; bad ones fail with exit 1 and
    a message naming the file and what is wrong, and leave no output behind."""
    wood = {"name": "oak", "E_L": 9.3e9, "E_R": 1.43e9, "E_T": 0.76e9, "nu_LR": 0.35, "nu_LT": 0.448, "nu_RT": 0.56,
            "G_LR": 0.83e9, "G_LT": 0.75e9, "G_RT": 0.2e9, "density": 1000}
    good = os.path.join(work, "good.json")
    with open(good, "w") as f:
        json.dump({"materials": [wood, {"name": "iso", "E": E, "nu": NU, "density": RHO}],
                   "rules": [{"material": "iso", "kind": "branch"},
                             {"material": "oak", "kind": ["trunk", "joint"], "radius": [0.1, 0.2], "order": 0}],
                   "default": "green_wood"}, f)
    stem = os.path.join(work, "good")
    r = subprocess.run([exe, "mesh", inp, "-o", stem + ".inp", "-o", stem + ".msh", "-o", stem + ".vtu",
                        "--materials", good, "--report", stem + ".json", "-q"], capture_output=True, text=True)
    check(r.returncode == 0, "a valid rule file meshes (status %d: %s)" % (r.returncode, r.stderr.strip()))
    if r.returncode == 0:
        mats = json.load(open(stem + ".json"))["trees"][0]["materials"]
        check([m["name"] for m in mats] == ["oak"], "the trunk takes the rule for trunks of radius 0.1-0.2: %s" % mats)
        deck = open(stem + ".inp").read()
        check("*MATERIAL, NAME=oak" in deck and "*SOLID SECTION, ELSET=MAT_oak, MATERIAL=oak" in deck,
              ".inp has the material and its section")
        check('3 1 "oak"' in open(stem + ".msh").read(), ".msh has one physical volume per material (oak)")
    cases = [
        ("bad_json", '{\n  "materials": [\n    {"name": "a",, }\n  ]\n}\n', "bad_json.json:3: not valid JSON"),
        ("unknown_key", json.dumps({"materials": [dict(wood, E_l=1.0)], "default": "oak"}), 'unknown key "E_l"'),
        ("missing", json.dumps({"materials": [{k: v for k, v in wood.items() if k != "G_RT"}], "default": "oak"}),
         'missing "G_RT"'),
        ("negative", json.dumps({"materials": [dict(wood, E_T=-1.0)], "default": "oak"}), "E_T must be a positive"),
        ("indefinite", json.dumps({"materials": [dict(wood, nu_RT=1.5)], "default": "oak"}), "indefinite"),
        ("unknown_material", json.dumps({"materials": [wood], "rules": [{"material": "pine"}]}),
         'unknown material "pine"'),
        ("bad_kind", json.dumps({"materials": [wood], "rules": [{"material": "oak", "kind": "leaf"}]}),
         'unknown kind "leaf"'),
        ("no_match", json.dumps({"materials": [wood], "rules": [{"material": "oak", "kind": "joint"}]}),
         "no rule matches piece trunk_0"),
    ]
    for name, text, expect in cases:
        path = os.path.join(work, name + ".json")
        with open(path, "w") as f:
            f.write(text)
        out = os.path.join(work, name + ".inp")
        r = subprocess.run([exe, "mesh", inp, "-o", out, "--materials", path, "-q"], capture_output=True, text=True)
        msg = r.stderr.strip()
        check(r.returncode == 1 and path in msg and expect in msg and not os.path.exists(out),
              "%s: exit 1 naming the file and '%s' (got %d: %s)" % (name, expect, r.returncode, msg))
    missing = os.path.join(work, "absent.json")
    r = subprocess.run([exe, "mesh", inp, "-o", os.path.join(work, "x.inp"), "--materials", missing, "-q"],
                       capture_output=True, text=True)
    check(r.returncode == 1 and missing in r.stderr, "an absent rule file: exit 1 naming it (%s)" % r.stderr.strip())


def main():
    exe, ccx, work, case = sys.argv[1:5]
    inp = sys.argv[5] if len(sys.argv) > 5 else None
    extra = sys.argv[6:]
    if case != "rules" and not shutil.which(ccx) and not os.path.exists(ccx):
        skip("CalculiX (ccx) not found; install calculix-ccx to run the solver checks")
    if inp is not None and inp != "Y" and not os.path.exists(inp):
        skip("input %s not found" % inp)
    os.makedirs(work, exist_ok=True)
    if case == "tree_loads":
        case_tree_loads(exe, ccx, work, inp, extra)
        return 0
    {"trunk_static": case_trunk_static, "trunk_frequency": case_trunk_frequency,
     "trunk_orthotropic": case_trunk_orthotropic, "rules": case_rules}[case](exe, ccx, work, inp)


if __name__ == "__main__":
    run_checks(main)
