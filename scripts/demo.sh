#!/usr/bin/env bash
# The README's first command: set up, then run arbormesh's main job on bundled examples: mesh
# the bundled trunk (examples/trees/straight_trunk.swc) into .msh and .vtu with a report, and
# check a synthetic L-system tree made by examples/lsystem_tree_main.cpp.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build/demo
build/app/arbormesh mesh examples/trees/straight_trunk.swc -o build/demo/trunk.msh -o build/demo/trunk.vtu \
  -o build/demo/trunk.ply --report build/demo/trunk_report.json
echo "demo: wrote build/demo/trunk.msh, trunk.vtu, trunk.ply and trunk_report.json"
build/examples/arbormesh-lsystem --joints 25 --seed 7 -o build/demo/tree.mtg -o build/demo/tree.swc
build/app/arbormesh check build/demo/tree.mtg
