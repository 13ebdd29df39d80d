#!/usr/bin/env bash
# Joints per second on walnut.mtg at default sizing, with triangle counts: builds every joint
# surface once on one thread and once on all threads (oneTBB) and checks, by a checksum of every
# coordinate and triangle, that both give bit-identical surfaces. Also prints the time per stage
# and how many joints needed a second remeshing route. Builds only its own target.
#
# usage: bench/bench_joints.sh [BUILD_DIR] [FILE] [MAX_JOINTS]
#   BUILD_DIR   a configured tree that includes bench/joints.cmake (default: build/)
#   FILE        tree file (default: ../shared/data/mtg/walnut.mtg)
#   MAX_JOINTS  only the first MAX_JOINTS joints (default: all)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-$here/../build}"
file="${2:-$here/../../shared/data/mtg/walnut.mtg}"
ninja -C "$build" arbormesh_bench_joints >/dev/null
exe="$(find "$build" -name arbormesh_bench_joints -type f -perm -u+x | head -n 1)"
exec "$exe" "$file" ${3:+"$3"}
