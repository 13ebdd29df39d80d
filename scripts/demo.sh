#!/usr/bin/env bash
# The README's first command: set up, then run arbormesh on a bundled example tree (a synthetic
# L-system tree made by examples/lsystem_tree_main.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build/examples/arbormesh-lsystem --joints 25 --seed 7 -o build/demo_tree.mtg -o build/demo_tree.swc
build/app/arbormesh check build/demo_tree.mtg
