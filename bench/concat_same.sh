#!/usr/bin/env bash
# concat_same.sh - are two builds' concatenations the same, bit for bit? For each build (a source
# tree with its build/ folder): every tests/concat case for seeds 1..SEEDS dumped by concat_dump
# (outcome, counts, residuals, every pose as hex floats), and `foldspace concat` of each demo level
# with --seed 1 (the written level compared byte for byte, and the printed lines). A build from
# before fs_concat_solve returned fs_status gets its dump tool compiled here (FS_CONCAT_OLD_API).
# Usage: bench/concat_same.sh BASE_TREE NEW_TREE [SEEDS] [LEVEL ...]   (levels: names in content/levels)
# Exit 0 when everything is identical. Outputs in $CONCAT_SAME_OUT (default /tmp/concat_same).
set -u
BASE=$(cd "$1" && pwd); NEW=$(cd "$2" && pwd); SEEDS=${3:-3}; shift 3 2>/dev/null || shift $#
LEVELS=${*:-"house3_2d house3_4d ring8_4d tunnel pillared pillared_fig18 red_blue"}
OUT=${CONCAT_SAME_OUT:-/tmp/concat_same}
mkdir -p "$OUT"
dump_tool() {   # $1 tree -> path of its concat_dump
  local t=$1
  if [ -x "$t/build/tests/concat/concat_dump" ]; then echo "$t/build/tests/concat/concat_dump"; return; fi
  local src="$OUT/concat_dump_old.c" exe="$OUT/concat_dump_$(echo "$t" | tr / _)"
  cp "$NEW/tests/concat/concat_dump.c" "$src"
  local b="$t/build"
  gcc -O2 -std=c17 -D_DEFAULT_SOURCE -DFS_CONCAT_HAS_WORLD=1 -DFS_CONCAT_OLD_API -I"$t/engine/concat" -I"$t/engine/base" \
      -I"$t/engine/math" -I"$t/engine/world" -I"$t/shaders" -I"$t/tests/concat" "$src" -o "$exe" \
      "$b/tests/concat/libconcat_cases.a" "$b/engine/concat/libfs_concat.a" "$b/engine/world/libfs_world.a" \
      "$b/engine/base/libfs_base.a" "$b/engine/math/libfs_math.a" -lqhull_r -lm || exit 2
  echo "$exe"
}
rc=0
for side in base new; do
  t=$BASE; [ $side = new ] && t=$NEW
  # CONCAT_SAME_KEEP_BASE=1: reuse the base outputs of an earlier run in $OUT
  if [ $side = base ] && [ "${CONCAT_SAME_KEEP_BASE:-0}" = 1 ] && [ -s "$OUT/base/cases.txt" ]; then continue; fi
  d=$(dump_tool "$t")
  mkdir -p "$OUT/$side"
  /usr/bin/time -f "%U" -o "$OUT/$side/cases.cpu" nice "$d" --seeds "$SEEDS" > "$OUT/$side/cases.txt"
  for lv in $LEVELS; do
    /usr/bin/time -f "%U" -o "$OUT/$side/$lv.cpu" nice "$t/build/foldspace" concat "$NEW/content/levels/$lv.json" \
        -o "$OUT/$side/$lv.out.json" --seed 1 --quiet > "$OUT/$side/$lv.log" 2>&1
    echo $? >> "$OUT/$side/$lv.log"
  done
done
if cmp -s "$OUT/base/cases.txt" "$OUT/new/cases.txt"; then
  echo "cases (seeds 1..$SEEDS, $(grep -c seed "$OUT/new/cases.txt") solves): identical (CPU s base $(cat "$OUT/base/cases.cpu"), new $(cat "$OUT/new/cases.cpu"))"
else echo "cases: DIFFERENT"; diff "$OUT/base/cases.txt" "$OUT/new/cases.txt" | head -5; rc=1; fi
for lv in $LEVELS; do
  same=identical
  # the printed lines but the wall time ("..., 1.23 s")
  cmp -s <(sed -E 's/, [0-9.]+ s$//' "$OUT/base/$lv.log") <(sed -E 's/, [0-9.]+ s$//' "$OUT/new/$lv.log") || same="DIFFERENT log"
  if [ -f "$OUT/base/$lv.out.json" ] || [ -f "$OUT/new/$lv.out.json" ]; then
    cmp -s "$OUT/base/$lv.out.json" "$OUT/new/$lv.out.json" || same="DIFFERENT level"
  fi
  [ "$same" = identical ] || rc=1
  echo "$lv: $same (exit $(tail -1 "$OUT/new/$lv.log"); CPU s base $(cat "$OUT/base/$lv.cpu"), new $(cat "$OUT/new/$lv.cpu"))"
done
exit $rc
