#!/usr/bin/env bash
# Times the whole outer surface (issue 4): `arbormesh mesh INPUT -o surface.off --report`, no
# tetrahedra, and prints one row per input: joints, branches, surface triangles, seconds per
# stage (regularize, model: ball placement and collisions, joints, branches, surface: assembly
# and checks), the total of the command, peak memory (/usr/bin/time), and whether CGAL finds the
# written surface closed, outward and free of self-intersections (tests/arbormesh_surface_check,
# built with the tests; '-' when absent).
#   bash bench/bench_surface.sh [BUILD_DIR] [INPUT...]
# Without inputs: synthetic trees of 10, 100, 500 and 2000 joints (examples/arbormesh-lsystem,
# seed 1) and walnut.mtg when ../shared/data is present. Build first (cmake --build build).
# Target: walnut's surface under 60 s on 2 cores.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build}"
shift || true
exe="$build/app/arbormesh"
gen="$build/examples/arbormesh-lsystem"
checker="$build/tests/arbormesh_surface_check"
[ -x "$exe" ] || { echo "bench_surface: $exe not found (build first)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
inputs=("$@")
if [ ${#inputs[@]} -eq 0 ]; then
  for j in 10 100 500 2000; do
    "$gen" -j "$j" -s 1 -o "$work/lsystem_$j.mtg" -q
    inputs+=("$work/lsystem_$j.mtg")
  done
  walnut="$here/../../shared/data/mtg/walnut.mtg"
  [ -f "$walnut" ] && inputs+=("$walnut")
fi
printf "%-20s %6s %8s %9s %8s %8s %8s %8s %8s %8s %8s %6s\n" input joints branches triangles regularize model joints \
  branches surface total peak_MiB valid
for in in "${inputs[@]}"; do
  name="$(basename "$in")"
  if ! err="$(/usr/bin/time -f %M -o "$work/rss" "$exe" mesh "$in" -o "$work/s.off" --report "$work/r.json" -q 2>&1)"; then
    printf "%-20s failed: %s\n" "$name" "$(echo "$err" | head -c 200)"
    continue
  fi
  valid="-"
  if [ -x "$checker" ]; then
    if "$checker" "$work/s.off" >/dev/null 2>&1; then valid=yes; else valid=NO; fi
  fi
  /usr/bin/python3 - "$work/r.json" "$name" "$(cat "$work/rss")" "$valid" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name = sys.argv[2]; rss_mib = int(sys.argv[3]) / 1024.0; valid = sys.argv[4]
joints = branches = tris = 0; s = {}
for t in r["trees"]:
    joints += t["pieces"]["joints"]; branches += t["pieces"]["branches"]
    tris += t.get("surface", {}).get("triangles", 0)
    for k, v in t["seconds"].items(): s[k] = s.get(k, 0.0) + v
print("%-20s %6d %8d %9d %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.0f %6s" % (
    name[:20], joints, branches, tris, s.get("regularize", 0), s.get("model", 0), s.get("joints", 0),
    s.get("branches", 0), s.get("surface", 0), r["seconds_total"], rss_mib, valid))
PY
done
echo "(seconds, wall clock on all cores; total includes reading and writing the .off)"
