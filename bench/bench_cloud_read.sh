#!/usr/bin/env bash
# Reading point clouds (issue 24): a generated cloud of N points (default 1,000,000; a leaning
# cylinder of bark with noise, UTM-like coordinates 512 km / 5,400 km out, intensity) written
# as LAS 1.2 point format 1, LAS 1.4 point format 6 with an extra-bytes field, a space-separated
# text file with a header, and binary PLY, each read by `arbormesh check FILE` (the whole
# process: read, statistics). Prints per file its bytes, the median wall-clock and CPU seconds
# of RUNS runs, the CPU seconds less the process's start-up, points per CPU second of reading
# and the peak memory (/usr/bin/time).
#   bench/bench_cloud_read.sh BUILD_DIR [POINTS] [RUNS]
set -euo pipefail
build=${1:?usage: bench_cloud_read.sh BUILD_DIR [POINTS] [RUNS]}
points=${2:-1000000}
runs=${3:-5}
arbormesh="$build/app/arbormesh"
[ -x "$arbormesh" ] || { echo "bench_cloud_read: $arbormesh not built (cmake --build $build --target arbormesh)" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# The generator: python3's standard library only (struct), deterministic.
python3 - "$dir" "$points" <<'PY'
import math, random, struct, sys
out, n = sys.argv[1], int(sys.argv[2])
random.seed(24)
base = (512345.0, 5412345.0, 812.0)
pts, inten = [], []
for i in range(n):
    t = random.random() * 2 * math.pi
    z = random.random() * 20.0
    r = 0.3 * (1 - z / 25) + random.gauss(0, 0.003)
    pts.append((base[0] + r * math.cos(t) + 0.02 * z, base[1] + r * math.sin(t), base[2] + z))
    inten.append(int(20000 + 15000 * math.cos(t) * (1 - z / 20) + random.random() * 1000))
lo = [min(p[k] for p in pts) for k in range(3)]
hi = [max(p[k] for p in pts) for k in range(3)]
scale, offset = 0.001, (500000.0, 5400000.0, 0.0)

def las(path, minor, fmt, extra):
    header = 375 if minor == 4 else 227
    std = {1: 28, 6: 30}[fmt]
    record = std + (4 if extra else 0)
    vlr = 54 + 192 if extra else 0
    h = bytearray(header)
    h[0:4] = b"LASF"
    h[24], h[25] = 1, minor
    struct.pack_into("<HIIBHI", h, 94, header, header + vlr, 1 if extra else 0, fmt, record, 0 if fmt >= 6 else n)
    struct.pack_into("<3d3d6d", h, 131, scale, scale, scale, *offset, hi[0], lo[0], hi[1], lo[1], hi[2], lo[2])
    if minor == 4:
        struct.pack_into("<Q", h, 247, n)
    v = bytearray(vlr)
    if extra:
        v[2:11] = b"LASF_Spec"
        struct.pack_into("<HH", v, 18, 4, 192)
        v[54 + 2] = 9  # float
        v[54 + 4:54 + 13] = b"deviation"
    s = struct.Struct("<iiiH" + ("BBbBH" if fmt == 1 else "BBBBhHd") + ("d" if fmt == 1 else "") + ("f" if extra else ""))
    with open(path, "wb") as f:
        f.write(h)
        f.write(v)
        for (x, y, z), i in zip(pts, inten):
            X, Y, Z = (round((c - o) / scale) for c, o in zip((x, y, z), offset))
            fields = [X, Y, Z, i] + ([0, 0, 0, 0, 0, 0.0] if fmt == 1 else [0, 0, 0, 0, 0, 0, 0.0])
            if extra:
                fields.append(0.5)
            f.write(s.pack(*fields))

las(out + "/cloud_12_f1.las", 2, 1, False)
las(out + "/cloud_14_f6_extra.las", 4, 6, True)
with open(out + "/cloud.xyz", "w") as f:
    f.write("x y z intensity\n")
    f.writelines("%.3f %.3f %.3f %d\n" % (x, y, z, i) for (x, y, z), i in zip(pts, inten))
with open(out + "/cloud.ply", "wb") as f:
    f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
             "property double z\nproperty float intensity\nend_header\n" % n).encode())
    s = struct.Struct("<dddf")
    for (x, y, z), i in zip(pts, inten):
        f.write(s.pack(x, y, z, i))
PY

# Wall clock and CPU seconds (user + sys) of one run; the machines are shared, so CPU seconds
# are the steadier figure. `arbormesh --version` gives the process's own start-up cost.
measure() { /usr/bin/time -f "%e %U %S %M" "$@" 2>&1 >/dev/null | tail -1; }
median() { sort -g | sed -n "$(( (runs + 1) / 2 ))p"; }
startup_cpu=$(for _ in $(seq "$runs"); do measure "$arbormesh" --version; done | awk '{print $2 + $3}' | median)
echo "start-up (arbormesh --version): $startup_cpu s CPU, median of $runs"
echo
echo "| file | bytes | points | median wall s | median CPU s | CPU s less start-up | points/s (CPU) | peak MiB |"
echo "|---|---|---|---|---|---|---|---|"
for f in cloud_12_f1.las cloud_14_f6_extra.las cloud.xyz cloud.ply; do
  path="$dir/$f"
  read_points=$("$arbormesh" check "$path" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["cloud"]["points"])')
  rows=$(for _ in $(seq "$runs"); do measure "$arbormesh" check "$path"; done)
  wall=$(echo "$rows" | awk '{print $1}' | median)
  cpu=$(echo "$rows" | awk '{print $2 + $3}' | median)
  peak=$(echo "$rows" | awk '{print $4}' | sort -g | tail -1)
  net=$(echo "$cpu - $startup_cpu" | bc -l)
  printf "| %s | %s | %s | %.2f | %.2f | %.2f | %.2fM | %.0f |\n" "$f" "$(stat -c %s "$path")" "$read_points" "$wall" "$cpu" \
    "$net" "$(echo "$read_points / $net / 1000000" | bc -l)" "$(echo "$peak / 1024" | bc -l)"
done
