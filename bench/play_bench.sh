#!/bin/bash
# play_bench.sh - `foldspace play --bench` on every demo level, a base build and this one in one run.
#
#   bench/play_bench.sh BASE_BUILD NEW_BUILD [FRAMES] [SCALE] [LEVEL...]
#
# Both builds run the same scripted walk (`play --bench FRAMES`, the first 5 frames left out) in a
# 1280x720 window under Xvfb (depth 24) at SCALE of the window (default 0.25: 320x180); LEVEL names
# (e.g. red_blue) pick levels, default every level in content/levels. Per level the new build runs,
# then the base right after it, so that the load of the (shared) machine falls on both alike; the
# line "ratio" is new fps / base fps.
# A BASE_BUILD whose `play` has no --bench (before f968f07) needs bench/play_base.patch applied: it
# then replays the walk that NEW_BUILD's run records (env FS_PLAY_SCALE sets its render scale).
set -euo pipefail
base=$1 new=$2 frames=${3:-60} scale=${4:-0.25}
shift $(($# < 4 ? $# : 4))
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
xvfb=(xvfb-run -a -s "-screen 0 1280x720x24")
base_has_bench=0
"$base/foldspace" play --help 2>&1 | grep -q -- "--bench" && base_has_bench=1
levels=()
if [ $# -gt 0 ]; then
  for l in "$@"; do levels+=("$root/content/levels/$l.json"); done
else
  for l in "$root"/content/levels/*.json; do case $l in *.game.json) ;; *) levels+=("$l") ;; esac; done
fi
fps() { sed -n 's/^[a-z]*: [0-9]* frames in [^:]*: \([0-9.]*\) fps.*/\1/p' | head -1; }
for level in "${levels[@]}"; do
  name=$(basename "$level" .json)
  new_out=$("${xvfb[@]}" "$new/foldspace" play "$level" --bench "$frames" --size 1280x720 --render-scale "$scale" \
            --record "$tmp/$name.txt" 2>&1 | grep -E "^bench:" || true)
  if [ $base_has_bench = 1 ]; then
    base_out=$("${xvfb[@]}" "$base/foldspace" play "$level" --bench "$frames" --size 1280x720 --render-scale "$scale" 2>&1 \
               | grep -E "^bench:" || true)
  else
    base_out=$(FS_PLAY_SCALE=$scale "${xvfb[@]}" "$base/foldspace" play "$level" --replay "$tmp/$name.txt" \
               --max-frames "$frames" --size 1280x720 2>&1 | grep -E "^base:|^window:" || true)
  fi
  echo "== $name"
  echo "  base:"
  echo "$base_out" | sed 's/^/    /'
  echo "  new:"
  echo "$new_out" | sed 's/^/    /'
  b=$(echo "$base_out" | fps) n=$(echo "$new_out" | fps)
  if [ -n "$b" ] && [ -n "$n" ]; then awk -v b="$b" -v n="$n" 'BEGIN { if (b > 0) printf "  ratio new/base fps: %.2f\n", n / b }'; fi
done
