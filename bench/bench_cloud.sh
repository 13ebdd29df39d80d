#!/usr/bin/env bash
# Point cloud to skeletons (issue 24, paper §3) on a synthetic scan of about one million points:
# L-system trees side by side scanned by examples/arbormesh-scan (bark spacing 12 mm, leaves,
# ground), skeletonized in the same process. Prints seconds per stage, the total, the peak
# memory (/usr/bin/time -v) and the stage that dominates. Target: under 30 s and 2 GiB on 2 cores.
#   bench/bench_cloud.sh BUILD_DIR [TREES]   (default 17 trees of 20 joints: ~1.0 M points)
set -euo pipefail
build=${1:?usage: bench_cloud.sh BUILD_DIR [TREES]}
trees=${2:-17}
scan="$build/examples/arbormesh-scan"
[ -x "$scan" ] || { echo "bench_cloud: $scan not built (cmake --build $build --target arbormesh-scan)" >&2; exit 1; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
/usr/bin/time -v "$scan" --trees "$trees" --joints 20 --spacing 0.012 --skeletonize >"$log" 2>&1
points=$(awk '/ points \(/ {print $1}' "$log")
generation=$(sed -n 's/.* points (\(.*\) s)/\1/p' "$log")
peak=$(awk -F: '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$log")
found=$(awk '$1 == "trees" {print $2}' "$log")
echo "| points | trees found | stage | seconds |"
echo "|---|---|---|---|"
echo "| $points | $found/$trees | (scan generation, not timed below) | $generation |"
awk -v p="$points" -v f="$found/$trees" '$1 == "stage" {printf "| %s | %s | %s | %.2f |\n", p, f, $2, $3}' "$log"
echo
echo "peak memory: $peak MiB"
awk '$1 == "stage" && $2 != "total" && $3 > best {best = $3; name = $2} END {printf "dominant stage: %s (%.2f s)\n", name, best}' "$log"
