#!/usr/bin/env python3
"""Runs one stage of one tree (an `arbormesh` command) and records what came of it.

    run_tree.py --status OUT/tree_0/volume.status.json --name tree_0 --stage volume \
        --input tree.mtg --tree 0 --nodes N --joints J -- arbormesh mesh tree.mtg --tree 0 -o ...

The status JSON (written last, atomically) holds the fields of a row of `arbormesh batch`'s
summary: status ("meshed" or "failed"), the error message (arbormesh's last `arbormesh: error:`
line: the piece and skeleton nodes for a meshing failure), seconds, the peak memory of arbormesh
and of its mesher workers (from its --report when there is one, else the process's own), the
element counts and quality. The command's output goes to <stage>.log beside it. A failed tree
exits 0 so that Snakemake goes on with the others (--fail-on-tree-error: exit with arbormesh's
status instead).
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time


def last_error(log_path):
    prefix = "arbormesh: error: "
    last = ""
    with open(log_path, errors="replace") as f:
        for line in f:
            if line.startswith(prefix):
                last = line[len(prefix):].rstrip("\n")
    return last


def report_figures(report_path, row):
    try:
        with open(report_path) as f:
            rep = json.load(f)
    except (OSError, ValueError):
        return
    row["peak_memory_mib"] = rep.get("peak_memory_mib", row["peak_memory_mib"])
    row["peak_memory_mesher_mib"] = rep.get("peak_memory_mesher_mib", 0.0)
    trees = rep.get("trees") or [{}]
    t = trees[0]
    if "volume" in t:
        row["tetrahedra"] = t["volume"].get("tetrahedra")
        row["mesh_nodes"] = t["volume"].get("nodes")
    if "surface" in t:
        row["surface_triangles"] = t["surface"].get("triangles")
    if "quality" in t:
        row["min_dihedral_deg"] = t["quality"].get("min_dihedral_deg")
        row["max_radius_edge"] = t["quality"].get("max_radius_edge")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--status", required=True)
    ap.add_argument("--name", required=True)
    ap.add_argument("--stage", required=True)
    ap.add_argument("--input", required=True)
    ap.add_argument("--tree", type=int, required=True)
    ap.add_argument("--nodes", type=int, default=0)
    ap.add_argument("--joints", type=int, default=0)
    ap.add_argument("--fail-on-tree-error", action="store_true")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command and a.command[0] == "--" else a.command
    if not cmd:
        ap.error("no command after --")
    folder = os.path.dirname(os.path.abspath(a.status))
    os.makedirs(folder, exist_ok=True)
    log_path = os.path.join(folder, a.stage + ".log")
    report_path = None
    if "--report" in cmd:
        report_path = cmd[cmd.index("--report") + 1]
        if os.path.exists(report_path):
            os.remove(report_path)  # a report from an earlier run is not this one's
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
    seconds = time.monotonic() - t0
    rc = proc.returncode
    row = {
        "name": a.name, "input": a.input, "tree": a.tree, "stage": a.stage, "nodes": a.nodes, "joints": a.joints,
        "status": "meshed" if rc == 0 else "failed", "exit_code": rc if rc >= 0 else 128 - rc,
        "seconds": seconds,
        # ru_maxrss of the largest child waited for: arbormesh itself (KiB on Linux)
        "peak_memory_mib": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0,
        "peak_memory_mesher_mib": 0.0, "mesh_nodes": None, "tetrahedra": None, "surface_triangles": None,
        "min_dihedral_deg": None, "max_radius_edge": None, "error": "", "command": cmd,
    }
    if rc == 0:
        if report_path:
            report_figures(report_path, row)
    elif rc < 0:
        row["error"] = f"killed by signal {-rc}" + (
            "; the kernel's out-of-memory killer sends this: raise memory_factor" if -rc == 9 else "")
    else:
        row["error"] = last_error(log_path) or f"{cmd[0]} exited with status {rc}"
    tmp = a.status + ".tmp"
    with open(tmp, "w") as f:
        json.dump(row, f, indent=2)
        f.write("\n")
    os.replace(tmp, a.status)
    if rc != 0:
        print(f"arbormesh: {a.name} ({a.stage}): failed: {row['error']}", file=sys.stderr)
        if a.fail_on_tree_error:
            os.remove(a.status)
            return rc if rc > 0 else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
