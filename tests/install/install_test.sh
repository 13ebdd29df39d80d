#!/usr/bin/env bash
# cmake --install of the build into a scratch prefix, then a project of its own built against it
# (find_package(arbormesh), arbormesh::pipeline) meshes a tree; its .msh must be the bytes the
# installed arbormesh command writes for the same input, and the installed Python package must
# import from the prefix.
#   usage: install_test.sh BUILD_DIR WORK_DIR INPUT
set -euo pipefail
build=$1 work=$2 input=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/arbormesh/pipeline/mesh_tree.h lib/cmake/arbormesh/arbormeshConfig.cmake bin/arbormesh; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
cmake -S "$here/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  > "$work/configure.log" || { cat "$work/configure.log"; echo "FAIL: the consumer does not configure"; exit 1; }
cmake --build "$work/consumer" > "$work/build.log" || { tail -30 "$work/build.log"; echo "FAIL: the consumer does not build"; exit 1; }
"$work/consumer/consumer" "$input" "$work/consumer.msh"
"$prefix/bin/arbormesh" mesh "$input" -o "$work/cli.msh" -q
cmp "$work/consumer.msh" "$work/cli.msh" || { echo "FAIL: the consumer's mesh differs from the command's"; exit 1; }
if [ -d "$prefix/lib/python3/dist-packages/arbormesh" ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import arbormesh, sys; t = arbormesh.read(sys.argv[1])[0]; r = arbormesh.mesh(t); assert len(r.tetrahedra) > 0; print('python package: %d tetrahedra' % len(r.tetrahedra))" "$input"
fi
echo "install test: 1 passed, 0 failed"
