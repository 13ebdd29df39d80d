#!/usr/bin/env bash
# Installs the Debian packages arbormesh needs (only those missing), then configures and builds
# it in build/ (Release). Safe to run again: it does only what is left to do.
#   ARBORMESH_BUILD_DIR   build folder (default: build)
#   ARBORMESH_CMAKE_ARGS  extra arguments for cmake's configure step
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev libopenmesh-dev libgmsh-dev
  libeigen3-dev libboost-graph-dev libnanoflann-dev libtbb-dev libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libgtest-dev libmatio-dev zlib1g-dev
  python3 python3-dev python3-numpy python3-pybind11 python3-meshio python3-gmsh calculix-ccx time snakemake
  chromium  # the HTML report's test opens it headless (tests/report/report_test.py)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir="${ARBORMESH_BUILD_DIR:-build}"
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  # shellcheck disable=SC2086
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${ARBORMESH_CMAKE_ARGS:-}
fi
cmake --build "$build_dir" -j "$(nproc)"
