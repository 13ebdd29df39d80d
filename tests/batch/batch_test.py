#!/usr/bin/env python3
"""End-to-end tests of `arbormesh batch` and of the Snakemake workflow (workflows/).

    batch_test.py MODE ARBORMESH LSYSTEM SCRATCH [--snakefile workflows/Snakefile]

MODE is one of
  run       three small trees (a treetools forest of two L-system trees, and one L-system MTG made to
            fail on purpose by its manifest line: --max-joint-balls 1), plus a file that cannot be
            read: summary rows, statuses, exit 2, the failing tree's message (the joint and its
            nodes), the good trees' meshes read back (element counts as the summary says, tags)
  resume    a second run skips every complete tree; a damaged output is redone (and comes back
            byte for byte); an interrupted run (SIGINT, and SIGKILL of batch itself) leaves no
            child running and nothing a rerun takes as done
  usage     wrong mesh options are bad usage (exit 1) before any tree starts
  workflow  snakemake -j 2 on the same three trees: its summary, and the same meshes as batch
            byte for byte (skipped, exit 77, without snakemake)
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

FAILURES = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        FAILURES.append(what)


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def make_inputs(lsystem, d):
    """forest.txt (two trees), lonely.mtg (fails by its manifest line), broken.swc, trees.manifest."""
    os.makedirs(d, exist_ok=True)
    lines = []
    for seed in (3, 5):
        p = os.path.join(d, f"seed{seed}.txt")
        r = run([lsystem, "--joints", 2, "--seed", seed, "-o", p, "-q"])
        assert r.returncode == 0, r.stderr
        with open(p) as f:
            lines.append(f.read().splitlines())
        os.remove(p)
    with open(os.path.join(d, "forest.txt"), "w") as f:  # one tree per data line, one header
        f.write("\n".join(lines[0] + [lines[1][-1]]) + "\n")
    r = run([lsystem, "--joints", 3, "--seed", 4, "-o", os.path.join(d, "lonely.mtg"), "-q"])
    assert r.returncode == 0, r.stderr
    with open(os.path.join(d, "broken.swc"), "w") as f:
        f.write("# a node whose parent does not exist\n1 1 0 0 0 0.5 -1\n2 3 0 0 1 0.4 7\n")
    with open(os.path.join(d, "trees.manifest"), "w") as f:
        f.write("# the forest with the batch's options; the lone tree with too few balls allowed per joint\n"
                "forest.txt\n"
                "lonely.mtg --max-joint-balls 1   # fails on purpose: its joints have more balls\n"
                "broken.swc\n")
    return os.path.join(d, "trees.manifest")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def msh_elements(path):
    """Tetrahedra (4- or 10-node) and physical names of an ASCII MSH 4.1 file."""
    tets, names = 0, []
    with open(path) as f:
        lines = iter(f.read().splitlines())
    for line in lines:
        if line == "$PhysicalNames":
            n = int(next(lines))
            for _ in range(n):
                names.append(next(lines).split('"')[1])
        elif line == "$Elements":
            blocks = int(next(lines).split()[0])
            for _ in range(blocks):
                _, _, etype, count = (int(v) for v in next(lines).split())
                for _ in range(count):
                    next(lines)
                if etype in (4, 11):
                    tets += count
    return tets, names


# Coarse meshes keep the tests fast (about 1 s a tree); the option also goes through batch's
# pass-through and the workflow's configuration.
FAST = ["--segments-per-circumference", "12"]


def batch(arbormesh, inputs, out, *extra, **kw):
    return run([arbormesh, "batch", *inputs, "-o", out, "--jobs", 2, *FAST, *extra], **kw)


def mode_run(a):
    manifest = make_inputs(a.lsystem, os.path.join(a.scratch, "in"))
    out = os.path.join(a.scratch, "out")
    t0 = time.monotonic()
    r = batch(a.arbormesh, [manifest], out)
    print(r.stdout, r.stderr, sep="\n")
    check(r.returncode == 2, f"exit status 2 when some trees failed (got {r.returncode}, {time.monotonic() - t0:.1f} s)")
    rows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
    check(sorted(rows) == ["broken", "forest_0", "forest_1", "lonely_0"], f"one row per tree: {sorted(rows)}")
    with open(os.path.join(out, "summary.json")) as f:
        sj = json.load(f)
    check(sj["meshed"] == 2 and sj["failed"] == 2, f"summary.json: 2 meshed, 2 failed ({sj['meshed']}, {sj['failed']})")
    for name in ("forest_0", "forest_1"):
        row = rows[name]
        check(row["status"] == "meshed" and row["error"] == "", f"{name} meshed")
        check(row["tree"] == name[-1] and row["input"].endswith("forest.txt"), f"{name}: input and tree index")
        msh = os.path.join(out, name, name + ".msh")
        tets, names = msh_elements(msh)
        check(tets > 0 and str(tets) == row["tetrahedra"], f"{name}: {tets} tetrahedra read back = summary's {row['tetrahedra']}")
        check("bark" in names and "base" in names and any(n.startswith("joint_") for n in names),
              f"{name}: physical groups bark, base, joint_* ({len(names)} names)")
        check(float(row["peak_memory_mib"]) > 10 and float(row["peak_memory_mesher_mib"]) > 1,
              f"{name}: peak memory {row['peak_memory_mib']} MiB, mesher workers {row['peak_memory_mesher_mib']} MiB")
        check(float(row["seconds"]) > 0 and 0 < float(row["min_dihedral_deg"]) < 90, f"{name}: seconds and quality")
        check(int(row["joints"]) >= 2, f"{name}: joints {row['joints']}")
        check(os.path.exists(os.path.join(out, name, "batch-record.json")), f"{name}: completion record")
    lonely = rows["lonely_0"]
    check(lonely["status"] == "failed", "lonely_0 failed")
    check("joint" in lonely["error"] and "node" in lonely["error"] and "--max-joint-balls" in lonely["error"],
          f"lonely_0's message names the joint, its nodes, the option: {lonely['error'][:160]}")
    check(os.path.exists(os.path.join(out, "lonely_0", "log.txt"))
          and not os.path.exists(os.path.join(out, "lonely_0", "batch-record.json"))
          and not os.path.exists(os.path.join(out, "lonely_0", "lonely_0.msh")),
          "lonely_0: its log kept, no mesh, no record")
    broken = rows["broken"]
    check(broken["status"] == "failed" and "broken.swc:" in broken["error"], f"broken.swc failed reading: {broken['error']}")
    check("lonely_0" in r.stderr and "broken" in r.stderr, "the failures are listed on stderr")
    check("forest_0" in r.stdout and "2 meshed" in r.stdout, "the table printed at the end")
    check(not [d for d in os.listdir(out) if d.endswith(".partial") or d.startswith(".batch-probe")],
          "no partial folders left")
    lines = [l for l in r.stderr.splitlines() if l.startswith(("forest_", "lonely_", "broken"))]
    check(len(lines) == 4, f"not a terminal: one line per tree ({len(lines)})")
    # Scheduling: the largest estimate starts first, two at a time with --jobs 2...
    started = sorted((t for t in sj["trees"] if t["started_s"] is not None), key=lambda t: t["started_s"])
    est = [t["memory_estimate_mib"] for t in started]
    check(len(started) == 3 and est == sorted(est, reverse=True), f"the largest estimate starts first {est}")
    check(started[1]["started_s"] < started[0]["started_s"] + started[0]["seconds"], "--jobs 2: two trees at once")
    # ... and one at a time when the memory budget holds less than two.
    out2 = os.path.join(a.scratch, "out_budget")
    r = batch(a.arbormesh, [os.path.join(os.path.dirname(manifest), "forest.txt")], out2, "--memory-limit", "150M")
    with open(os.path.join(out2, "summary.json")) as f:
        trees = sorted(json.load(f)["trees"], key=lambda t: t["started_s"])
    check(r.returncode == 0 and len(trees) == 2, f"forest.txt alone: exit 0 ({r.returncode})")
    check(trees[1]["started_s"] >= trees[0]["started_s"] + trees[0]["seconds"] - 0.05,
          f"--memory-limit 150M (estimates {trees[0]['memory_estimate_mib']:.0f} MiB): one tree at a time "
          f"({trees[0]['started_s']:.2f}+{trees[0]['seconds']:.2f} s, then {trees[1]['started_s']:.2f} s)")
    # --plan: largest first, the same names
    p = run([a.arbormesh, "batch", manifest, "-o", out, "--plan", *FAST])
    plan = json.loads(p.stdout)["jobs"]
    check(p.returncode == 0 and sorted(j["name"] for j in plan) == sorted(rows), "--plan lists the same jobs")
    mem = [j["memory_mib"] for j in plan]
    check(mem == sorted(mem, reverse=True), f"--plan: largest first {mem}")


def processes_with(text):
    """Processes whose command line mentions `text`."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmd and "batch_test.py" not in cmd:
            found.append((int(pid), cmd))
    return found


def wait_for_child(out, timeout=60):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if any(d.endswith(".partial") for d in os.listdir(out)) and processes_with(out + "/."):
            return True
        time.sleep(0.05)
    return False


def mode_resume(a):
    manifest = make_inputs(a.lsystem, os.path.join(a.scratch, "in"))
    out = os.path.join(a.scratch, "out")
    r = batch(a.arbormesh, [manifest], out)
    check(r.returncode == 2, f"first run: exit 2 ({r.returncode})")
    msh0 = os.path.join(out, "forest_0", "forest_0.msh")
    with open(msh0, "rb") as f:
        original = f.read()
    stamp = os.stat(msh0).st_mtime_ns
    t0 = time.monotonic()
    r = batch(a.arbormesh, [manifest], out)
    rows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
    check(rows["forest_0"]["status"] == "done before" and rows["forest_1"]["status"] == "done before",
          f"second run skips the complete trees ({rows['forest_0']['status']}, {time.monotonic() - t0:.1f} s)")
    check(rows["forest_0"]["tetrahedra"] != "", "a skipped tree keeps its figures in the summary")
    check(rows["lonely_0"]["status"] == "failed" and r.returncode == 2, "the failed tree is tried again, fails again")
    check(os.stat(msh0).st_mtime_ns == stamp, "a skipped tree's mesh is not rewritten")
    # A damaged output (one byte changed, same size) is found by its hash and redone.
    with open(msh0, "r+b") as f:
        f.seek(len(original) // 2)
        b = f.read(1)
        f.seek(len(original) // 2)
        f.write(b"0" if b != b"0" else b"1")
    r = batch(a.arbormesh, [manifest], out)
    rows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
    check(rows["forest_0"]["status"] == "meshed" and rows["forest_1"]["status"] == "done before",
          f"the damaged tree is redone, the other skipped ({rows['forest_0']['status']}, {rows['forest_1']['status']})")
    with open(msh0, "rb") as f:
        check(f.read() == original, "the redone mesh is byte for byte the first one")
    # Other options: the trees are redone.
    r = batch(a.arbormesh, [manifest], out, "--tip-cap-height", "0.5")
    rows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
    check(rows["forest_1"]["status"] == "meshed", "changed options: the trees are meshed again")

    # Interrupted runs: SIGINT (Ctrl-C), then SIGKILL of batch itself.
    for sig in (signal.SIGINT, signal.SIGKILL):
        shutil.rmtree(out)
        os.makedirs(out)
        proc = subprocess.Popen([a.arbormesh, "batch", manifest, "-o", out, "--jobs", "2", *FAST],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        started = wait_for_child(out)
        check(started, f"{sig.name}: a tree is being meshed")
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
        want = 130 if sig == signal.SIGINT else -9
        check(proc.returncode == want, f"{sig.name}: batch exits {want} ({proc.returncode})")
        t0 = time.monotonic()
        while processes_with(out) and time.monotonic() - t0 < 10:
            time.sleep(0.1)
        left = processes_with(out)
        check(not left, f"{sig.name}: no child left running ({left[:2]})")
        done = [d for d in os.listdir(out) if os.path.exists(os.path.join(out, d, "batch-record.json"))]
        for d in done:  # a tree finished before the signal: complete and checked
            tets, _ = msh_elements(os.path.join(out, d, d + ".msh"))
            check(tets > 0, f"{sig.name}: {d} finished before the signal, complete")
        check(len(done) < 2, f"{sig.name}: interrupted before every tree was done ({done})")
        if sig == signal.SIGINT:
            check(not [d for d in os.listdir(out) if d.endswith(".partial")], "SIGINT: partial folders removed")
            check("interrupted" in stderr, "SIGINT: says it was interrupted")
        r = batch(a.arbormesh, [manifest], out)
        rows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
        check(r.returncode == 2 and {rows["forest_0"]["status"], rows["forest_1"]["status"]} <= {"meshed", "done before"}
              and sum(row["status"] == "meshed" for row in rows.values()) == 2 - len(done),
              f"{sig.name}: the rerun meshes exactly the trees not done ({[rows[n]['status'] for n in sorted(rows)]})")
        with open(msh0, "rb") as f:
            check(f.read() == original, f"{sig.name}: the rerun's mesh is the first run's")


def mode_usage(a):
    manifest = make_inputs(a.lsystem, os.path.join(a.scratch, "in"))
    d = os.path.dirname(manifest)
    bad_manifest = os.path.join(d, "bad.manifest")
    with open(bad_manifest, "w") as f:
        f.write("forest.txt\nlonely.mtg --shrink 7\n")
    cases = [
        (["--shrink", "7"], "--shrink"),                       # out of range (the mesh command's own check)
        (["--no-such-option"], "no-such-option"),              # unknown
        (["--materials", os.path.join(d, "missing.json")], "missing.json"),  # checked by a dry mesh run
        (["--binary", "--msh-version", "2.2"], "--binary"),
        (["--tree", "1"], "--tree"),                           # batch's own business
        (["--format", "xyz"], "xyz"),
        (["--memory-limit", "lots"], "--memory-limit"),
    ]
    for i, (extra, name) in enumerate(cases):
        out = os.path.join(a.scratch, f"out{i}")
        t0 = time.monotonic()
        r = batch(a.arbormesh, [manifest], out, *extra)
        msg = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
        ran = [x for x in os.listdir(out) if not x.startswith(".")] if os.path.isdir(out) else []
        check(r.returncode == 1 and name in r.stderr and not ran,
              f"{' '.join(extra)}: exit 1 ({r.returncode}) in {time.monotonic() - t0:.1f} s, no tree run: {msg[:140]}")
    out = os.path.join(a.scratch, "out_bad_manifest")
    r = batch(a.arbormesh, [bad_manifest], out)
    check(r.returncode == 1 and "bad.manifest:2" in r.stderr and not os.path.isdir(os.path.join(out, "forest_0")),
          f"a manifest line's bad option: exit 1 naming the line: {r.stderr.strip()[:160]}")
    r = batch(a.arbormesh, [os.path.join(d, "nothing_here.mtg")], os.path.join(a.scratch, "out_missing"))
    check(r.returncode == 1 and "nothing_here.mtg" in r.stderr, f"a missing input: exit 1: {r.stderr.strip()[:120]}")


def mode_workflow(a):
    if not shutil.which("snakemake"):
        print("skipped: snakemake is not installed (Debian package snakemake; scripts/setup.sh installs it)")
        sys.exit(77)
    manifest = make_inputs(a.lsystem, os.path.join(a.scratch, "in"))
    wf = os.path.join(a.scratch, "wf")
    cfg = os.path.join(a.scratch, "config.yaml")
    with open(cfg, "w") as f:
        json.dump({"arbormesh": a.arbormesh, "outdir": wf, "inputs": [manifest], "options": FAST,
                   "stages": ["volume"], "volume_formats": ["msh"], "threads": 1}, f)  # JSON is YAML
    t0 = time.monotonic()
    r = run(["snakemake", "-s", a.snakefile, "--configfile", cfg, "-j", 2, "--directory", a.scratch, "-q"])
    print(r.stdout[-3000:], r.stderr[-3000:], sep="\n")
    check(r.returncode == 0, f"snakemake -j 2 finishes though a tree fails ({r.returncode}, {time.monotonic() - t0:.1f} s)")
    rows = {row["name"]: row for row in read_csv(os.path.join(wf, "summary.csv"))}
    check(sorted(rows) == ["broken", "forest_0", "forest_1", "lonely_0"], f"summary rows {sorted(rows)}")
    check(rows["forest_0"]["status"] == "meshed" and rows["forest_1"]["status"] == "meshed", "the forest's trees meshed")
    check(rows["lonely_0"]["status"] == "failed" and "joint" in rows["lonely_0"]["error"]
          and "--max-joint-balls" in rows["lonely_0"]["error"], f"lonely_0 failed: {rows['lonely_0']['error'][:120]}")
    check(rows["broken"]["status"] == "failed" and "broken.swc:" in rows["broken"]["error"], "broken.swc failed reading")
    for name in ("forest_0", "forest_1"):
        tets, _ = msh_elements(os.path.join(wf, name, name + ".msh"))
        check(str(tets) == rows[name]["tetrahedra"] and float(rows[name]["peak_memory_mesher_mib"]) > 0,
              f"{name}: {tets} tetrahedra as the summary says")
    # The same trees through batch: the same meshes, byte for byte.
    out = os.path.join(a.scratch, "batch")
    r = batch(a.arbormesh, [manifest], out)
    check(r.returncode == 2, "batch on the same trees: exit 2")
    for name in ("forest_0", "forest_1"):
        for ext in (".msh", ".parts.json"):
            with open(os.path.join(wf, name, name + ext), "rb") as f1, open(os.path.join(out, name, name + ext), "rb") as f2:
                b1, b2 = f1.read(), f2.read()
            check(b1 == b2 and len(b1) > 0, f"{name}{ext}: workflow and batch identical ({len(b1)} bytes)")
    brows = {row["name"]: row for row in read_csv(os.path.join(out, "summary.csv"))}
    check(brows["forest_0"]["tetrahedra"] == rows["forest_0"]["tetrahedra"], "the same element counts in both summaries")
    # A second snakemake run has nothing to do.
    r = run(["snakemake", "-s", a.snakefile, "--configfile", cfg, "-j", 2, "--directory", a.scratch, "-n"])
    check(r.returncode == 0 and "Nothing to be done" in (r.stdout + r.stderr), "a rerun of the workflow has nothing to do")


def main():
    import argparse
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["run", "resume", "usage", "workflow"])
    ap.add_argument("arbormesh")
    ap.add_argument("lsystem")
    ap.add_argument("scratch")
    ap.add_argument("--snakefile")
    a = ap.parse_args()
    a.arbormesh, a.lsystem, a.scratch = (os.path.abspath(p) for p in (a.arbormesh, a.lsystem, a.scratch))
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    {"run": mode_run, "resume": mode_resume, "usage": mode_usage, "workflow": mode_workflow}[a.mode](a)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
