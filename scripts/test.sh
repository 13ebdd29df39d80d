#!/usr/bin/env bash
# The README's second command and what CI runs: set up if needed, run the tests of the readers,
# the mutation test and the unit tests of the joints and the volume stage under AddressSanitizer
# + UndefinedBehaviorSanitizer, then the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

# Sanitizer build: the skeleton readers (skeleton files and point clouds), the cloud-to-skeleton
# stages and the mutation test, and the joints (the skin complex's
# own arena, the remesher) and the volume stage (the mesher workers, the stitcher, the parallel
# writers), whose executables register only their unit tests here (tests/CMakeLists.txt:
# SANITIZE_UNIT_ONLY; slow and real-data tests cost minutes each under the sanitizers).
san_dir=build-sanitize
if [ ! -f "$san_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$san_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARBORMESH_SANITIZE=ON
fi
cmake --build "$san_dir" -j "$(nproc)" --target arbormesh_skeleton_tests arbormesh_mutation_tests \
  arbormesh_cloud_readers_tests arbormesh_cloud_skeleton_tests arbormesh_joints_tests arbormesh_volume_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$san_dir" --output-on-failure -j "$(nproc)" -E "NOT_BUILT"

ctest --test-dir build --output-on-failure -j "$(nproc)"
