#!/usr/bin/env bash
# The README's first command: set up, then run arbormesh's main job on bundled examples: mesh
# the bundled trunk (examples/trees/straight_trunk.swc) into .msh and .vtu with a report, then
# grow a small synthetic L-system tree (examples/lsystem_tree_main.cpp), check it and mesh it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build/demo
build/app/arbormesh mesh examples/trees/straight_trunk.swc -o build/demo/trunk.msh -o build/demo/trunk.vtu \
  -o build/demo/trunk.ply --report build/demo/trunk_report.json
echo "demo: wrote build/demo/trunk.msh, trunk.vtu, trunk.ply and trunk_report.json"
# A small synthetic tree with joints: skin-surface joints, tubes, one stitched tagged mesh.
build/examples/arbormesh-lsystem --joints 8 --seed 1 --children-max 3 -o build/demo/tree.mtg
build/app/arbormesh check build/demo/tree.mtg
build/app/arbormesh mesh build/demo/tree.mtg -o build/demo/tree.msh -o build/demo/tree.vtu -o build/demo/tree.ply \
  --report build/demo/tree_report.json
echo "demo: wrote build/demo/tree.msh, tree.vtu, tree.ply, tree.parts.json and tree_report.json"
