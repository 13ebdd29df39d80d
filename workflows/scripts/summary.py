#!/usr/bin/env python3
"""The workflow's summary: every stage of every tree (status JSONs from run_tree.py), and the
inputs that could not be read (from the plan), as summary.csv and summary.json with the columns of
`arbormesh batch`'s summary plus the stage. Prints the failures."""
import argparse
import csv
import json
import os
import sys

COLUMNS = ["name", "input", "tree", "stage", "status", "seconds", "peak_memory_mib", "peak_memory_mesher_mib",
           "nodes", "joints", "tetrahedra", "surface_triangles", "min_dihedral_deg", "max_radius_edge", "error"]


def cell(v, digits=None):
    if v is None:
        return ""
    if digits is not None and isinstance(v, (int, float)):
        return f"{v:.{digits}f}"
    return str(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--plan", required=True)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--json", required=True)
    ap.add_argument("status", nargs="*")
    a = ap.parse_args()
    with open(a.plan) as f:
        plan = json.load(f)
    rows = []
    for j in plan["jobs"]:
        if j["tree"] < 0:
            rows.append({"name": j["name"], "input": j["input"], "tree": None, "stage": "read", "status": "failed",
                         "error": j.get("error", ""), "nodes": None, "joints": None})
    for path in a.status:
        with open(path) as f:
            rows.append(json.load(f))
    rows.sort(key=lambda r: (r["name"], r.get("stage", "")))
    digits = {"seconds": 2, "peak_memory_mib": 1, "peak_memory_mesher_mib": 1, "min_dihedral_deg": 2,
              "max_radius_edge": 2}
    for path in (a.csv, a.json):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(a.csv + ".tmp", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([cell(r.get(c), digits.get(c)) for c in COLUMNS])
    failed = [r for r in rows if r["status"] == "failed"]
    with open(a.json + ".tmp", "w") as f:
        json.dump({"trees": rows, "meshed": len(rows) - len(failed), "failed": len(failed)}, f, indent=2)
        f.write("\n")
    os.replace(a.csv + ".tmp", a.csv)
    os.replace(a.json + ".tmp", a.json)
    print(f"{len(rows)} tree stages: {len(rows) - len(failed)} meshed, {len(failed)} failed; summary in {a.csv}")
    for r in failed:
        print(f"arbormesh: error: {r['name']} ({r['input']}, {r.get('stage')}): {r.get('error', '')}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
