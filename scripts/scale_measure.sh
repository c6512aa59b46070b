#!/usr/bin/env bash
# Scale on one machine (docs/performance.md, "Scale"): a 16384 x 16384 pattern made by tiling
# the 2x2 plain against the 2x2 plain repeated to the same cloth, in a close-up and a far view;
# and a 10 M triangle mesh against a 200 k one. Inputs are generated in a temporary directory.
#
#   scripts/scale_measure.sh [WOVEN]      (default target/release/woven; needs valgrind)
#
# Prints, per pattern scene: the peak resident set of a 64x48 render (KiB), and from callgrind
# (only inside render_tile, cache simulation on) instructions, D1 and LL data misses per
# sample; per mesh: time and peak memory of `woven validate` (tessellation + BVH build) and the
# render throughput.
set -euo pipefail
WOVEN=$(readlink -f "${1:-target/release/woven}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
python3 - <<'EOF'
n = 16384
a, b = "01" * (n // 2) + "\n", "10" * (n // 2) + "\n"
with open("plain16k.txt", "w") as f:
    for _ in range(n // 2):
        f.write(b)
        f.write(a)
EOF
scene() { # name, pattern lines, camera lines
  printf "[render]\nresolution = [64, 48]\nspp = 4\nmax_depth = 4\naov = []\n\n[camera]\n%b\nfov = 30\n\n\
[environment]\nkind = 'sky'\nscale = 0.4\n\n[[light]]\nkind = 'directional'\n\
direction = [-0.55, 0.45, 0.35]\nirradiance = [4.0, 3.8, 3.4]\n\n[material.cloth]\nkind = 'woven'\n%b\n\n\
[[shape]]\nkind = 'rectangle'\nsize = [1.0, 1.0]\nmaterial = 'cloth'\n" "$3" "$2" > "$1.toml"
}
CLOSE="position = [0.0, -0.0012, 0.0012]\nlook_at = [0.0, 0.0, 0.0]"
FAR="position = [0.0, -1.4, 1.4]\nlook_at = [0.0, 0.0, 0.0]"
PLAIN="pattern = { name = 'plain' }\nrepeat = [8192, 8192]"
BIG="pattern = { file = 'plain16k.txt' }\nrepeat = [1, 1]"
scene plain_close "$PLAIN" "$CLOSE"
scene big_close "$BIG" "$CLOSE"
scene plain_far "$PLAIN" "$FAR"
scene big_far "$BIG" "$FAR"
echo "uptime: $(uptime)"
echo "scene        peak_KiB  Ir/sample  D1miss/sample  LLmiss/sample"
for s in plain_close big_close plain_far big_far; do
  peak=$( { /usr/bin/time -f "%M" "$WOVEN" render $s.toml -o $s.exr --no-png -q --threads 1 >/dev/null; } 2>&1 | tail -1)
  valgrind --tool=callgrind --cache-sim=yes --collect-atstart=no \
    --toggle-collect='woven_render::render::tile::render_tile*' --callgrind-out-file=$s.cg \
    "$WOVEN" render $s.toml -o $s.exr --no-png -q --threads 1 --resolution 32x24 --spp 2 >/dev/null 2>&1
  # events: Ir Dr Dw I1mr D1mr D1mw ILmr DLmr DLmw
  python3 - "$s" "$peak" $s.cg <<'EOF'
import sys
name, peak, path = sys.argv[1], sys.argv[2], sys.argv[3]
ev = tot = None
for line in open(path):
    if line.startswith("events:"):
        ev = line.split()[1:]
    if line.startswith("summary:") or line.startswith("totals:"):
        tot = [int(v) for v in line.split()[1:]]
v = dict(zip(ev, tot))
n = 32 * 24 * 2
print(f"{name:12} {peak:>9} {v['Ir'] / n:10.0f} {(v['D1mr'] + v['D1mw']) / n:14.1f} {(v['DLmr'] + v['DLmw']) / n:14.2f}")
EOF
done
# Meshes: 400 x 250 and 2500 x 2000 sphere segments are 200 000 and 10 000 000 triangles.
for m in "200k 400, 250" "10M 2500, 2000"; do
  set -- $m
  printf "[render]\nresolution = [160, 120]\nspp = 16\nmax_depth = 4\naov = []\n\n[camera]\n\
position = [0, -4, 2]\nlook_at = [0, 0, 0.8]\nfov = 35\n\n[material.m]\nalbedo = [0.7, 0.7, 0.7]\n\n\
[[shape]]\nkind = 'sphere'\nsegments = [$2 $3]\nmaterial = 'm'\ntranslate = [0, 0, 1]\n\n\
[[shape]]\nkind = 'rectangle'\nsize = [20, 20]\nmaterial = 'm'\n\n[[light]]\nkind = 'point'\n\
position = [2, -3, 4]\nintensity = [30, 30, 30]\n" > mesh$1.toml
done
echo "mesh   validate_s  validate_peak_KiB  render_peak_KiB"
for m in 200k 10M; do
  v=$( { /usr/bin/time -f "%e %M" "$WOVEN" validate mesh$m.toml >/dev/null; } 2>&1 | tail -1)
  r=$( { /usr/bin/time -f "%M" "$WOVEN" render mesh$m.toml -o m.exr --no-png -q --threads 2 >/dev/null; } 2>&1 | tail -1)
  echo "$m $v $r"
done
echo "render throughput, alternating runs (Msamples/s of woven's summary line, 2 threads):"
for i in 1 2 3; do
  for m in 200k 10M; do
    "$WOVEN" render mesh$m.toml -o m.exr --no-png -q --threads 2 | sed -E "s/.* ([0-9.]+) Msamples.*/$m \1/"
  done
done
echo "uptime: $(uptime)"
