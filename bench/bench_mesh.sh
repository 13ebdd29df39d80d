#!/usr/bin/env bash
# Times `arbormesh mesh` end to end and per stage, and prints one table row per input:
# pieces, surface triangles, tetrahedra, seconds per stage, tetrahedra per second, peak memory
# and bytes per tetrahedron, the share of time outside TetGen (model, surfaces, stitching
# check, export), and the reference: TetGen alone meshing the finished outer surface in one call
# (a second run writes the surface; ARBORMESH_BENCH_WHOLE=0 skips it). ARBORMESH_BENCH_RUNS=N
# (default 1) runs both N times in turn and shows the median of each: the machines are noisy.
#   bash bench/bench_mesh.sh [BUILD_DIR] [INPUT...]
# Without inputs: the bundled straight trunk and the walnut, mappleT and aRchi files when
# ../shared/data is present. Build first (cmake --build build). Inputs that fail to mesh are
# listed with arbormesh's error instead of figures.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
shift || true
exe="$build/app/arbormesh"
[ -x "$exe" ] || { echo "bench_mesh: $exe not found; build first" >&2; exit 1; }
inputs=("$@")
if [ ${#inputs[@]} -eq 0 ]; then
  inputs=("$here/examples/trees/straight_trunk.swc")
  data="$here/../shared/data"
  for f in mtg/mappleT_F_0.mtg qsm/aRchi_Tree_1_TreeQSM.txt mtg/walnut.mtg; do
    [ -f "$data/$f" ] && inputs+=("$data/$f")
  done
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf "%-28s %6s %9s %9s %8s %8s %8s %8s %9s %8s %7s %7s %7s %9s %6s\n" input pieces surf_tris tets model+surf tetgen check export total tets/s peak_MiB mesher B/tet whole_t/s ratio
runs="${ARBORMESH_BENCH_RUNS:-1}"
for in in "${inputs[@]}"; do
  name="$(basename "$in")"
  # RUNS rounds, each one arbormesh run then one reference run (A B A B ...: a drift of the
  # machine's speed reaches both alike); the row shows the median round of each.
  failed=""
  wholes=()
  for ((i = 0; i < runs; ++i)); do
    # Each run starts from the same state: no outputs of the last round to free when they are
    # replaced, and none of its gigabyte or so still being written back to disk.
    rm -f "$work/m.msh" "$work/m.vtu"
    sync
    if ! err="$(/usr/bin/time -f %M -o "$work/rss$i" "$exe" mesh "$in" -o "$work/m.msh" -o "$work/m.vtu" \
          --report "$work/r$i.json" -q 2>&1)"; then
      failed="$err"
      break
    fi
    # The reference: TetGen on the finished outer surface in one call (skip: ARBORMESH_BENCH_WHOLE=0).
    if [ "${ARBORMESH_BENCH_WHOLE:-1}" != 0 ] && [ -x "$build/arbormesh_bench_whole_surface" ]; then
      if [ "$i" = 0 ] && ! "$exe" mesh "$in" -o "$work/w.off" -q >/dev/null 2>&1; then rm -f "$work/w.off"; fi
      if [ -f "$work/w.off" ]; then
        wholes+=("$("$build/arbormesh_bench_whole_surface" "$work/w.off" 2>&1 |
                    sed -n 's/.*tets_per_second \([0-9]*\).*/\1/p')")
      fi
    fi
  done
  rm -f "$work/w.off"
  if [ -n "$failed" ]; then
    printf "%-28s failed: %s\n" "$name" "$(echo "$failed" | head -c 200)"
    continue
  fi
  /usr/bin/python3 - "$work" "$runs" "$name" "${wholes[@]}" <<'PY'
import json, statistics, sys
work, runs, name = sys.argv[1], int(sys.argv[2]), sys.argv[3]
wholes = [float(w) for w in sys.argv[4:] if w]
rounds = []
for i in range(runs):
    r = json.load(open("%s/r%d.json" % (work, i)))
    rounds.append((r["seconds_total"], i, r, int(open("%s/rss%d" % (work, i)).read()) / 1024.0))
rounds.sort(key=lambda x: (x[0], x[1]))
_, _, r, rss_mib = rounds[(len(rounds) - 1) // 2]  # the median round (the lower one of two)
whole = statistics.median(wholes) if wholes else 0.0
mesher_mib = r.get("peak_memory_mesher_mib", 0.0); workers = r.get("mesher_workers", 0)
pieces = tris = tets = 0; s = {}
for t in r["trees"]:
    pieces += t["pieces"]["joints"] + t["pieces"]["branches"]
    tris += t["pieces"]["surface_triangles"]
    tets += t.get("volume", {}).get("tetrahedra", 0)
    for k, v in t["seconds"].items(): s[k] = s.get(k, 0.0) + v
pre = s.get("model", 0) + s.get("joints", 0) + s.get("branches", 0) + s.get("surface", 0)
tg, chk, exp, tot = s.get("tetrahedralize", 0), s.get("check", 0), r.get("seconds_export", 0), r["seconds_total"]
# Memory per tetrahedron: the main process plus every worker holding its largest mesher run.
total_mib = rss_mib + max(workers, 1) * mesher_mib
rate = tets / tot if tot else 0
print("%-28s %6d %9d %9d %8.2f %8.2f %8.2f %8.2f %9.2f %8.0f %7.0f %7.0f %7.0f %9s %6s" % (
    name[:28], pieces, tris, tets, pre, tg, chk, exp, tot, rate, rss_mib, mesher_mib,
    total_mib * 1048576 / tets if tets else 0, "%.0f" % whole if whole else "-",
    "%.2f" % (rate / whole) if whole else "-"))
PY
done
echo "(seconds; 'tetgen' includes closing pieces with their disks; outside TetGen = model+surf + check + export;"
echo " peak_MiB: the main process; mesher: the largest TetGen run (a process of its own, one per worker);"
echo " B/tet: (peak_MiB + workers x mesher) per tetrahedron; whole_t/s: TetGen alone on the finished"
echo " outer surface in one call, tetrahedra per second, the reference for tets/s; ratio: tets/s / whole_t/s;"
echo " ARBORMESH_BENCH_RUNS=N: N rounds of both, the median of each shown; every arbormesh run"
echo " writes its .msh and .vtu afresh, after a sync)"
