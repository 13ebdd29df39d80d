#!/usr/bin/env bash
# Times `arbormesh mesh` end to end and per stage, and prints one table row per input:
# pieces, surface triangles, tetrahedra, seconds per stage, tetrahedra per second, peak memory
# and bytes per tetrahedron, and the share of time outside TetGen (model, surfaces, stitching
# check, export).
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
printf "%-28s %6s %9s %9s %8s %8s %8s %8s %9s %8s %7s %7s\n" input pieces surf_tris tets model+surf tetgen check export total tets/s peak_MiB B/tet
for in in "${inputs[@]}"; do
  name="$(basename "$in")"
  if ! err="$(/usr/bin/time -f %M -o "$work/rss" "$exe" mesh "$in" -o "$work/m.msh" -o "$work/m.vtu" \
        --report "$work/r.json" -q 2>&1)"; then
    printf "%-28s failed: %s\n" "$name" "$(echo "$err" | head -c 200)"
    continue
  fi
  /usr/bin/python3 - "$work/r.json" "$name" "$(cat "$work/rss")" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name = sys.argv[2]; rss_mib = int(sys.argv[3]) / 1024.0
pieces = tris = tets = 0; s = {}
for t in r["trees"]:
    pieces += t["pieces"]["joints"] + t["pieces"]["branches"]
    tris += t["pieces"]["surface_triangles"]
    tets += t.get("volume", {}).get("tetrahedra", 0)
    for k, v in t["seconds"].items(): s[k] = s.get(k, 0.0) + v
pre = s.get("model", 0) + s.get("joints", 0) + s.get("branches", 0) + s.get("surface", 0)
tg, chk, exp, tot = s.get("tetrahedralize", 0), s.get("check", 0), r.get("seconds_export", 0), r["seconds_total"]
print("%-28s %6d %9d %9d %8.2f %8.2f %8.2f %8.2f %9.2f %8.0f %7.0f %7.0f" % (
    name[:28], pieces, tris, tets, pre, tg, chk, exp, tot, tets / tot if tot else 0, rss_mib,
    rss_mib * 1048576 / tets if tets else 0))
PY
done
echo "(seconds; 'tetgen' includes closing pieces with their disks; outside TetGen = model+surf + check + export)"
