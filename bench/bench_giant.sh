#!/usr/bin/env bash
# Giant trees (issue 25): synthetic L-system trees of growing size meshed end to end, side by
# side in one run, one table row per tree: joints, pieces, tetrahedra, seconds per stage, total,
# peak memory (arbormesh's process and its largest mesher worker), and the cost per joint of each
# stage in milliseconds, so that a stage growing faster than linearly shows as a growing column.
# With ARBORMESH_BENCH_SPEEDUP=1 every tree is meshed again on one thread and the row gets the
# speed-up of all threads over one.
#   bash bench/bench_giant.sh [BUILD_DIR] [JOINTS...]      (default: 100 1000 5000 10000)
#   ARBORMESH_BENCH_SEED (default 1), ARBORMESH_BENCH_TIMEOUT seconds per run (default 1800)
# A tree that fails or times out gets its error (or "timed out") instead of figures. Build first.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
shift || true
exe="$build/app/arbormesh"
gen="$build/examples/arbormesh-lsystem"
for x in "$exe" "$gen"; do [ -x "$x" ] || { echo "bench_giant: $x not found; build first" >&2; exit 1; }; done
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(100 1000 5000 10000)
seed="${ARBORMESH_BENCH_SEED:-1}"
limit="${ARBORMESH_BENCH_TIMEOUT:-1800}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "bench_giant: $(date -u +%F' '%H:%M) UTC, $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), seed $seed"
printf "%7s %6s %9s %8s %8s %8s %8s %8s %8s %8s %8s %8s  %s\n" joints pieces tets model joints_s tubes tets_s rest total peak_MiB worker speedup "ms/joint: model joints tubes tets rest"
run() {  # run TREE REPORT THREADS -> status; /usr/bin/time's peak in $work/rss
  timeout "$limit" /usr/bin/time -f %M -o "$work/rss" "$exe" mesh "$1" -o "$work/m.msh" --report "$2" \
    --threads "$3" -q > "$work/err" 2>&1
}
for n in "${sizes[@]}"; do
  tree="$work/tree_$n.mtg"
  "$gen" --joints "$n" --seed "$seed" -o "$tree" > /dev/null || { printf "%7s generator failed\n" "$n"; continue; }
  rm -f "$work/m.msh"
  run "$tree" "$work/r.json" 0
  status=$?
  if [ $status -ne 0 ]; then
    why="$( [ $status -eq 124 ] && echo "timed out after ${limit} s" || tail -c 300 "$work/err" | tr '\n' ' ')"
    printf "%7s failed: %s\n" "$n" "$why"
    continue
  fi
  rss="$(tail -1 "$work/rss")"
  one=""
  if [ "${ARBORMESH_BENCH_SPEEDUP:-0}" = 1 ]; then
    rm -f "$work/m.msh"
    run "$tree" "$work/r1.json" 1 && one="$work/r1.json"
  fi
  /usr/bin/python3 - "$work/r.json" "$rss" "$n" "$one" <<'PY'
import json, sys
report, rss_kib, n, one = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
r = json.load(open(report))
t = r["trees"][0]
stages = dict(t["seconds"])  # stage -> seconds
stages["export"] = r.get("seconds_export", 0.0)
def group(st):
    model = st.get("regularize", 0) + st.get("model", 0)
    joints, tubes, tets = st.get("joints", 0), st.get("branches", 0), st.get("tetrahedralize", 0)
    rest = sum(st.values()) - model - joints - tubes - tets
    return model, joints, tubes, tets, rest
model, joints, tubes, tets, rest = group(stages)
total = r["seconds_total"]
pieces = t["pieces"]["joints"] + t["pieces"]["branches"]
speedup = "-"
if one:
    total_one = json.load(open(one))["seconds_total"]
    speedup = "%.2f" % (total_one / total)
per = lambda x: "%.1f" % (1000.0 * x / n)
print("%7d %6d %9d %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %8.0f %8.0f %8s  %s %s %s %s %s" % (
    n, pieces, t["volume"]["tetrahedra"], model, joints, tubes, tets, rest, total, rss_kib / 1024.0,
    r.get("peak_memory_mesher_mib", 0), speedup, per(model), per(joints), per(tubes), per(tets), per(rest)))
PY
done
