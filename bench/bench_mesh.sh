#!/usr/bin/env bash
# Times `arbormesh mesh` end to end and per stage, and prints one table row per input:
# pieces, surface triangles, tetrahedra, seconds per stage, tetrahedra per second, peak memory
# and bytes per tetrahedron, the share of time outside TetGen (model, surfaces, stitching
# check, export), and the reference: TetGen alone meshing the finished outer surface in one call
# (a second run writes the surface; ARBORMESH_BENCH_WHOLE=0 skips it).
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
printf "%-28s %6s %9s %9s %8s %8s %8s %8s %9s %8s %7s %7s %7s %9s\n" input pieces surf_tris tets model+surf tetgen check export total tets/s peak_MiB mesher B/tet whole_t/s
for in in "${inputs[@]}"; do
  name="$(basename "$in")"
  if ! err="$(/usr/bin/time -f %M -o "$work/rss" "$exe" mesh "$in" -o "$work/m.msh" -o "$work/m.vtu" \
        --report "$work/r.json" -q 2>&1)"; then
    printf "%-28s failed: %s\n" "$name" "$(echo "$err" | head -c 200)"
    continue
  fi
  # The reference: TetGen on the finished outer surface in one call (skip: ARBORMESH_BENCH_WHOLE=0).
  whole=""
  if [ "${ARBORMESH_BENCH_WHOLE:-1}" != 0 ] && [ -x "$build/arbormesh_bench_whole_surface" ] &&
     "$exe" mesh "$in" -o "$work/w.off" -q >/dev/null 2>&1; then
    whole="$("$build/arbormesh_bench_whole_surface" "$work/w.off" 2>&1 | sed -n 's/.*tets_per_second \([0-9]*\).*/\1/p')"
  fi
  /usr/bin/python3 - "$work/r.json" "$name" "$(cat "$work/rss")" "${whole:-0}" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name = sys.argv[2]; rss_mib = int(sys.argv[3]) / 1024.0
whole = float(sys.argv[4])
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
print("%-28s %6d %9d %9d %8.2f %8.2f %8.2f %8.2f %9.2f %8.0f %7.0f %7.0f %7.0f %9s" % (
    name[:28], pieces, tris, tets, pre, tg, chk, exp, tot, tets / tot if tot else 0, rss_mib, mesher_mib,
    total_mib * 1048576 / tets if tets else 0, "%.0f" % whole if whole else "-"))
PY
done
echo "(seconds; 'tetgen' includes closing pieces with their disks; outside TetGen = model+surf + check + export;"
echo " peak_MiB: the main process; mesher: the largest TetGen run (a process of its own, one per worker);"
echo " B/tet: (peak_MiB + workers x mesher) per tetrahedron; whole_t/s: TetGen alone on the finished"
echo " outer surface in one call, tetrahedra per second, the reference for tets/s)"
