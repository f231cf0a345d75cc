#!/usr/bin/env bash
# concat_same_world.sh - the same-world check of issue 13 item 3 over every demo level that
# concatenates: for each, tests/concat/test_concat_render concatenates it (cutting rooms where it
# must), renders the reference on the computed poses and the GPU on the original, uncut level from
# the level camera and two turned views (96x54), and, for a cut level, the GPU on the cut level
# against the GPU on the original. 2-manifold levels (house3_2d) are checked the same way: both
# tracers render m = 2 as a 1-D view stretched over the rows. Prints one markdown table row per level.
# Usage: bench/concat_same_world.sh [BUILD_DIR] [LEVEL ...]   (default build/, every level below)
# Exit 0 when every level's test passed. Logs in $SAME_WORLD_OUT (default /tmp/concat_same_world).
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build}; shift 2>/dev/null || true
LEVELS=${*:-"house3_2d house3_4d ring8_4d tunnel pillared pillared_fig18 red_blue two_shadows seasons bench_torus3 bench_lattice"}
OUT=${SAME_WORLD_OUT:-/tmp/concat_same_world}
mkdir -p "$OUT"
T=$B/tests/concat/test_concat_render
[ -x "$T" ] || { echo "no $T (build the tests first)"; exit 2; }
args_of() {   # the arguments of tests/concat/CMakeLists.txt
  case $1 in
    red_blue) echo "red_blue.json joints 0 cuts 2" ;;
    two_shadows) echo "two_shadows.json joints 0 cuts 4" ;;
    pillared_fig18) echo "$ROOT/tests/concat/data/pillared_fig18_res4.json joints 0 meshref 1" ;;   # the brute-force reference on the full dragon takes too long
    bench_torus3) echo "bench_torus3.json split 13 dim 6" ;;
    bench_lattice) echo "bench_lattice.json split 13 dim 6 near 1" ;;
    *) echo "$1.json joints 0" ;;
  esac
}
rc=0
echo "| level | n | joints | cuts | largest residual link | max angle error | same id (3 views) | colour within 2/255 (3 views) | max colour diff | GPU cut vs uncut (max /255) | CPU s | result |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for lv in $LEVELS; do
  log=$OUT/$lv.log
  # shellcheck disable=SC2046
  /usr/bin/time -f "%U" -o "$OUT/$lv.cpu" nice "$T" $(args_of "$lv") > "$log" 2>&1
  st=$?
  [ $st = 0 ] || rc=1
  n=$(sed -nE 's/.*: n = ([0-9]+), ([0-9]+) joint.*largest ([^ ]+) .*Rot E_A - T\| = ([^ ]+)$/\1 \2 \3 \4/p' "$log" | head -1)
  set -- $n
  dim=${1:--}; joints=${2:--}; link=${3:--}; ang=${4:--}
  cuts=$(sed -nE 's/.*: ([0-9]+) box\(es\) cut.*/\1/p' "$log" | head -1)
  split=$(sed -nE 's/.*: ([0-9]+) cut\(s\):.*/\1/p' "$log" | head -1)
  [ -n "$split" ] && cuts="$split (room split)"
  ids=$(sed -nE 's/.*view +[-+0-9]+ deg: same id ([0-9.]+)%.*/\1%/p' "$log" | paste -sd/ -)
  maxc=$(sed -nE 's/.*colour on same id: max ([0-9]+)\/255.*/\1/p' "$log" | sort -n | tail -1)
  # colour within 2/255: 100% - (pixels over 2/255) / pixels
  good=$(sed -nE 's/.*same id [0-9.]+% \(([0-9]+)\/([0-9]+)\).* ([0-9]+) over 2\/255$/\1 \2 \3/p' "$log" |
         awk '{printf "%s%.2f%%", (NR > 1 ? "/" : ""), 100 * ($1 - $3) / $2}')
  cvu=$(sed -nE 's/.*cut vs uncut level \(GPU, intrinsic\): max colour diff ([0-9]+)\/255.*/\1/p' "$log" | paste -sd/ -)
  res=passed; [ $st = 0 ] || res="**FAILED** ($log)"
  echo "| $lv | $dim | $joints | ${cuts:-0} | $link | $ang | ${ids:--} | ${good:--} | ${maxc:--}/255 | ${cvu:--} | $(cat "$OUT/$lv.cpu") | $res |"
done
exit $rc
