#!/usr/bin/python3
"""The whole-tree surface of real inputs, checked by CGAL from the written file.

usage: whole_surface.py ARBORMESH SURFACE_CHECK WORKDIR INPUT [INPUT...] [-- extra arbormesh options]

For each INPUT, runs `arbormesh mesh INPUT -o surface.off --report report.json` with default
options and checks: arbormesh succeeds; arbormesh_surface_check (CGAL's own OFF reader and
Polygon Mesh Processing, not arbormesh's code) finds a closed, outward-oriented triangle mesh
without self-intersections, pieces included (two branches crossing each other would show here
and nowhere else: every piece is checked on its own inside arbormesh); the report's enclosed
volume is within 10% of the regularized skeleton's union volume; the surface has as many faces as
the report says. Prints 'N passed, N failed'.
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from checks import check, run_checks, skip  # noqa: E402


def main():
    args = sys.argv[1:]
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    exe, tool, work = args[:3]
    os.makedirs(work, exist_ok=True)
    if not any(os.path.exists(inp) for inp in args[3:]):
        skip("none of %s is present" % " ".join(args[3:]))
    for inp in args[3:]:
        name = os.path.basename(inp)
        if not os.path.exists(inp):
            print("SKIPPED: %s is absent" % inp)
            continue
        off, rep = os.path.join(work, name + ".off"), os.path.join(work, name + ".json")
        r = subprocess.run([exe, "mesh", inp, "-o", off, "--report", rep, "-q"] + extra, capture_output=True, text=True)
        check(r.returncode == 0, "%s: arbormesh exit status %d %s" % (name, r.returncode, r.stderr.strip()[:300]))
        if r.returncode != 0:
            continue
        c = subprocess.run([tool, off], capture_output=True, text=True)
        lines = c.stdout.strip().splitlines()
        check(c.returncode == 0, "%s: CGAL finds the surface closed, outward and free of self-intersections: %s"
              % (name, "; ".join(lines[1:])))
        report = json.load(open(rep))
        faces = sum(t["surface"]["triangles"] for t in report["trees"])
        check(lines and lines[0].startswith("faces %d " % faces), "%s: CGAL reads the %d faces of the report (%s)"
              % (name, faces, lines[0] if lines else "nothing"))
        for t in report["trees"]:
            ratio = t["surface"].get("volume_ratio", 0.0)
            check(abs(ratio - 1.0) < 0.1, "%s: enclosed volume within 10%% of the skeleton's union (ratio %.4f)"
                  % (name, ratio))
        print("%s: %d faces, %s" % (name, faces, "; ".join(lines[1:])))


if __name__ == "__main__":
    run_checks(main)
