#!/bin/bash
# play_bench.sh - `foldspace play --bench` on every demo level, the base build and this one in one run.
#
#   bench/play_bench.sh BASE_BUILD NEW_BUILD [FRAMES] [SCALE]
#
# BASE_BUILD: a build of the base commit with bench/play_base.patch applied (that commit has no
# --bench: the patch adds a fixed render scale, env FS_PLAY_SCALE, and prints frame-time percentiles
# at exit); it replays the walk that NEW_BUILD's `--bench` records, so both walk the same path.
# Both run in a 1280x720 window under Xvfb (depth 24) at SCALE of the window (default 0.25: 320x180),
# FRAMES frames (default 60), the first 5 left out. Per level the new build runs, then the base right
# after it, so that the load of the (shared) machine falls on both alike.
set -euo pipefail
base=$1 new=$2 frames=${3:-60} scale=${4:-0.25}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for level in "$root"/content/levels/*.json; do
  case $level in *.game.json) continue ;; esac
  name=$(basename "$level" .json)
  new_out=$(xvfb-run -a -s "-screen 0 1280x720x24" "$new/foldspace" play "$level" --bench "$frames" --size 1280x720 \
            --render-scale "$scale" --record "$tmp/$name.txt" 2>&1 | grep -E "^bench:" || true)
  base_out=$(FS_PLAY_SCALE=$scale xvfb-run -a -s "-screen 0 1280x720x24" "$base/foldspace" play "$level" --replay "$tmp/$name.txt" \
             --max-frames "$frames" --size 1280x720 2>&1 | grep -E "^base:|^window:" || true)
  echo "== $name"
  echo "$base_out" | sed 's/^/  /'
  echo "$new_out" | sed 's/^/  /'
done
