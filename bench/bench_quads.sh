#!/usr/bin/env bash
# The all-quad surface (issue 23, `arbormesh mesh --quads`) side by side with what it is judged
# against, in one run:
#  1. walnut (../shared/data/mtg/walnut.mtg, or ARBORMESH_SHARED_DATA_DIR): the quad stage's
#     seconds beside the triangle joint stage's of the same run (the report's seconds.quads,
#     split into joint patches and tubes, and seconds.joints); skipped when the file is absent.
#  2. Synthetic L-system trees of 20, 100 and 500 joints (or JOINTS...): arbormesh's quads and
#     Blender's Skin modifier (bench/blender_skin.py, when /usr/bin/blender is installed; else
#     that column says so): seconds, quad share, closed, self-intersecting face pairs (arbormesh's
#     quads split into triangles and checked by CGAL: arbormesh_surface_check from the tests).
#   bash bench/bench_quads.sh [BUILD_DIR] [JOINTS...]     ARBORMESH_BENCH_SEED (default 1)
# A run that fails gets its error instead of figures. Build first (arbormesh, arbormesh-lsystem,
# arbormesh_surface_check).
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
shift || true
exe="$build/app/arbormesh"
gen="$build/examples/arbormesh-lsystem"
check="$build/tests/arbormesh_surface_check"
for x in "$exe" "$gen"; do [ -x "$x" ] || { echo "bench_quads: $x not found; build first" >&2; exit 1; }; done
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(20 100 500)
seed="${ARBORMESH_BENCH_SEED:-1}"
data="${ARBORMESH_SHARED_DATA_DIR:-$here/../shared/data}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "bench_quads: $(date -u +%F' '%H:%M) UTC, $(nproc) cores, seed $seed"

field() {  # field REPORT EXPR -> the value of trees[0] EXPR in the JSON report
  "$python" -c "import json,sys; t=json.load(open(sys.argv[1]))['trees'][0]; print($2)" "$1"
}

# Self-intersecting pairs of a quad .obj: its quads split along the shorter diagonal, as OFF,
# through CGAL.
quad_self_intersections() {
  [ -x "$check" ] || { echo "n/a"; return; }
  "$python" - "$1" "$work/q.off" <<'PY'
import sys
v, f = [], []
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0] == "v": v.append(tuple(map(float, p[1:4])))
    if p and p[0] == "f":
        a, b, c, d = (int(x) - 1 for x in p[1:5])
        d2 = lambda i, j: sum((x - y) ** 2 for x, y in zip(v[i], v[j]))
        f += [(a, b, c), (a, c, d)] if d2(a, c) <= d2(b, d) else [(a, b, d), (b, c, d)]
with open(sys.argv[2], "w") as o:
    o.write("OFF\n%d %d 0\n" % (len(v), len(f)))
    o.writelines("%r %r %r\n" % p for p in v)
    o.writelines("3 %d %d %d\n" % t for t in f)
PY
  "$check" "$work/q.off" 0 | awk '/self-intersecting pairs/ {print $3}'
}

echo "== walnut: quad stage vs triangle joint stage (one run)"
walnut="$data/mtg/walnut.mtg"
if [ -f "$walnut" ]; then
  ( "$exe" mesh "$walnut" --quads -o "$work/w.obj" --report "$work/w.json" -q ) 2> "$work/err"
  status=$?
  if [ $status -eq 0 ]; then
    printf "%10s %10s %12s %12s %10s %8s\n" joints_s quads_s quad_joints_s quad_tubes_s ratio quads
    field "$work/w.json" "'%10.2f %10.2f %12.2f %12.2f %10.2f %8d' % (t['seconds']['joints'], t['seconds']['quads'], t['quads']['seconds_joints'], t['quads']['seconds_tubes'], t['seconds']['quads'] / t['seconds']['joints'], t['quads']['quads'])"
  else
    echo "walnut failed (exit $status): $(tail -c 300 "$work/err" | tr '\n' ' ')"
  fi
else
  echo "walnut skipped: $walnut not found"
fi

echo "== synthetic trees: arbormesh --quads vs Blender's Skin modifier"
have_blender=0
[ -x /usr/bin/blender ] && have_blender=1
[ $have_blender -eq 0 ] && echo "(Blender not installed: its columns are skipped)"
printf "%7s | %9s %7s %6s %5s | %9s %7s %6s %5s\n" joints am_s am_quad am_cl am_si bl_s bl_quad bl_cl bl_si
for n in "${sizes[@]}"; do
  tree="$work/tree_$n.mtg"
  "$gen" --joints "$n" --seed "$seed" -o "$tree" > /dev/null || { printf "%7s generator failed\n" "$n"; continue; }
  am="failed"
  ( "$exe" mesh "$tree" --quads -o "$work/a.obj" --report "$work/a.json" -q ) 2> "$work/err"
  status=$?
  if [ $status -eq 0 ]; then
    si="$(quad_self_intersections "$work/a.obj")"
    am="$(field "$work/a.json" "'%9.2f %7s %6s' % (t['seconds']['quads'] + t['seconds']['joints'] + t['seconds']['branches'] + t['seconds']['model'], '100%', 'yes' if t['quads']['closed'] else 'no')") $(printf "%5s" "$si")"
  else
    am="failed (exit $status): $(tail -c 120 "$work/err" | tr '\n' ' ')"
  fi
  bl="skipped"
  if [ $have_blender -eq 1 ]; then
    "$exe" convert "$tree" -o "$work/tree.swc" > /dev/null 2>&1
    line="$(timeout 1800 /usr/bin/blender -b --factory-startup --python "$here/bench/blender_skin.py" -- "$work/tree.swc" 2>/dev/null | grep '^skin')"
    if [ -n "$line" ]; then
      bl="$(echo "$line" | awk '{printf "%9.2f %6.1f%% %6s %5s", $3, 100 * $7 / $5, $9, $11}')"
    else
      bl="failed"
    fi
  fi
  printf "%7s | %s | %s\n" "$n" "$am" "$bl"
done
