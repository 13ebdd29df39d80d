#!/usr/bin/env bash
# Times `arbormesh check FILE` on the largest real input files and on a generated 10,000-joint
# L-system tree, and prints a table: file, size, nodes, min and median wall seconds.
# Builds nothing: it uses the binaries of an existing build.
#
# usage: bench/bench_check.sh [BUILD_DIR] [-n RUNS]
#   BUILD_DIR  a configured and built tree (default: build/ of this checkout)
#   -n RUNS    timed runs per file after one untimed warm-up (default 5)
# environment:
#   ARBORMESH_DATA  folder of the real files (default: ../shared/data beside the checkout)
#
# Whole-process wall time, measured with `date +%s.%N` around each run, so it includes start-up
# and reading the file from the page cache. These machines are shared: quote medians.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=""
runs=5
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) runs="${2:?-n needs a number}"; shift 2 ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) build="$1"; shift ;;
  esac
done
if [[ -z "$build" ]]; then build="$repo/build"; fi
if ! [[ "$runs" =~ ^[0-9]+$ ]] || (( runs < 1 )); then
  echo "bench_check: -n needs a positive number, got '$runs'" >&2
  exit 1
fi

arbormesh="$build/app/arbormesh"
lsystem="$build/examples/arbormesh-lsystem"
data="${ARBORMESH_DATA:-$repo/../shared/data}"
if [[ ! -x "$arbormesh" ]]; then
  echo "bench_check: $arbormesh not found: build first (cmake --build $build)" >&2
  exit 2
fi

scratch="$(mktemp -d "${TMPDIR:-/tmp}/arbormesh-bench.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT

files=()
for rel in mtg/walnut.mtg mtg/mappleT_F_0.mtg mtg/agraf.mtg qsm/aRchi_Tree_1_TreeQSM.txt \
           qsm/rTwig_QSM.csv treetools/tree.txt; do
  if [[ -f "$data/$rel" ]]; then files+=("$data/$rel"); else echo "bench_check: skipping $rel (not in $data)" >&2; fi
done
if [[ -x "$lsystem" ]]; then
  for ext in mtg swc; do
    if "$lsystem" -q --joints 10000 --seed 1 -o "$scratch/lsystem_10000_joints.$ext" 2>"$scratch/lsystem.err"; then
      files+=("$scratch/lsystem_10000_joints.$ext")
    else
      echo "bench_check: arbormesh-lsystem could not write .$ext: $(head -c 300 "$scratch/lsystem.err")" >&2
    fi
  done
else
  echo "bench_check: skipping the generated tree ($lsystem not built)" >&2
fi

now() { date +%s.%N; }

# Prints "min median" of the numbers on stdin.
min_median() {
  sort -g | awk '{ v[NR] = $1 } END {
    if (NR == 0) { print "- -"; exit }
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    printf "%.3f %.3f\n", v[1], m }'
}

human_size() {
  awk -v b="$1" 'BEGIN { if (b >= 1048576) printf "%.1f MB", b / 1048576; else printf "%.0f KB", b / 1024 }'
}

status=0
walnut_median=""
printf '%-30s %9s %9s %9s %9s  %s\n' "file" "size" "nodes" "min s" "median s" "note"
for f in "${files[@]}"; do
  name="$(basename "$f")"
  size="$(human_size "$(stat -c %s "$f")")"
  # Node count (summed over the file's trees) from the JSON statistics; also the warm-up run.
  if json="$("$arbormesh" check "$f" --json 2>"$scratch/err")"; then
    nodes="$(printf '%s\n' "$json" | grep -o '"nodes": *[0-9]*' | awk -F: '{ s += $2 } END { print s + 0 }')"
    note=""
  else
    nodes="-"
    note="check failed: $(head -c 120 "$scratch/err" | tr '\n' ' ')"
    status=1
  fi
  times=()
  for ((k = 0; k < runs; ++k)); do
    t0="$(now)"
    "$arbormesh" check "$f" >/dev/null 2>&1 || true
    t1="$(now)"
    times+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", b - a }')")
  done
  read -r tmin tmed < <(printf '%s\n' "${times[@]}" | min_median)
  [[ "$name" == walnut.mtg ]] && walnut_median="$tmed"
  printf '%-30s %9s %9s %9s %9s  %s\n' "$name" "$size" "$nodes" "$tmin" "$tmed" "$note"
done

echo
echo "$runs timed runs per file after one warm-up; whole-process wall time."
if [[ -n "$walnut_median" ]]; then
  verdict="$(awk -v m="$walnut_median" 'BEGIN { print (m < 0.3) ? "met" : "NOT met" }')"
  echo "target: walnut.mtg under 0.3 s -> median $walnut_median s: $verdict"
fi
exit "$status"
