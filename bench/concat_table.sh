#!/usr/bin/env bash
# concat_table.sh - the many-seed speed table of issue 13 in one command: every paper case of
# tests/concat (concat_bench) and every demo level that concatenates (`foldspace concat`, seeds
# 1..SEEDS), with success count, CPU time median / worst, dimension, joints, cuts and the largest
# residual link; with a BASE tree (a build of main beside this one) the same table for it first,
# in the same run, and the ratio of the medians. CPU time (user + sys) is reported because wall time
# on a shared machine measures the other jobs.
# Usage: bench/concat_table.sh [SEEDS [BASE_TREE]]   env: BASE_SEEDS (default SEEDS), CASES, LEVELS,
#   BASE_LEVELS (default LEVELS). A level is NAME[:FLAGS][@SEEDS] (FLAGS with commas for spaces;
#   @SEEDS caps the seeds of that level, for the slow joint searches).
set -u
HERE=$(cd "$(dirname "$0")/.." && pwd)
SEEDS=${1:-20}; BASE=${2:-}; BASE_SEEDS=${BASE_SEEDS:-$SEEDS}
CASES=${CASES:-"house house_yard band8 red_blue seasons pillared octahedral impossible chain100 house3 red_blue3 seasons3 pillared3 octahedral3"}
# level[:extra flags]; every demo level concatenates with no joint (red_blue and two_shadows cut
# across their loops, the bench 3-tori where they meet themselves, seasons uncut)
LEVELS=${LEVELS:-"house3_2d house3_4d ring8_4d tunnel pillared pillared_fig18 red_blue two_shadows seasons bench_torus3 bench_lattice"}
BASE_LEVELS=${BASE_LEVELS:-$LEVELS}
OUT=$(mktemp -d /tmp/concat_table.XXXX)
# the concatenated levels are written below the repository root (it holds .foldspace-root), since a
# level whose sky map lies outside the output folder's content root is refused (seasons.json)
LVOUT=$(mktemp -d "$HERE/build/concat_table_out.XXXX")

levels_table() {   # $1 tree, $2 seeds, $3 levels
  local t=$1 n0=$2
  echo "| level | flags | success | CPU s median | CPU s worst | dim | joints | boxes cut | largest residual link |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for spec in $3; do
    local n=$n0 lv flags=""
    case $spec in *@*) n=${spec##*@}; [ "$n" -gt "$n0" ] && n=$n0; spec=${spec%@*};; esac
    lv=${spec%%:*}
    [ "$spec" != "$lv" ] && flags=${spec#*:}
    flags=${flags//,/ }
    : > "$OUT/rows"
    for s in $(seq 1 "$n"); do
      /usr/bin/time -f "%U %S" -o "$OUT/time" "$t/build/foldspace" concat "$HERE/content/levels/$lv.json" -o "$LVOUT/out.json" \
          --seed "$s" --quiet $flags > "$OUT/log" 2>&1
      local rc=$?
      local cpu=$(tail -1 "$OUT/time" | awk '{print $1 + $2}')
      local dim=$(sed -nE 's/^embedding dimension ([0-9]+), ([0-9]+) joint.*/\1 \2/p' "$OUT/log")
      local cuts=$(grep -o " cut in " "$OUT/log" | wc -l)
      local link=$(sed -nE 's/^largest residual link ([^,]+),.*/\1/p' "$OUT/log")
      echo "$rc $cpu ${dim:-- -} $cuts ${link:--}" >> "$OUT/rows"
    done
    python3 - "$lv" "$flags" "$OUT/rows" <<'PY'
import sys, statistics
lv, flags, rows = sys.argv[1], sys.argv[2], [l.split() for l in open(sys.argv[3])]
ok = [r for r in rows if r[0] == '0']
cpu = sorted(float(r[1]) for r in rows)
rng = lambda xs: '-' if not xs else (xs[0] if min(xs) == max(xs) else f'{min(xs)}-{max(xs)}')
dims = sorted({int(r[2]) for r in ok}); joints = sorted({int(r[3]) for r in ok}); cuts = sorted({int(r[4]) for r in ok})
links = [float(r[5]) for r in ok if r[5] != '-']
print(f"| {lv} | {flags or '-'} | {len(ok)}/{len(rows)} | {statistics.median(cpu):.3f} | {cpu[-1]:.3f} | "
      f"{rng(dims)} | {rng(joints)} | {rng(cuts)} | {max(links):.1e} |" if links else
      f"| {lv} | {flags or '-'} | {len(ok)}/{len(rows)} | {statistics.median(cpu):.3f} | {cpu[-1]:.3f} | - | - | - | - |")
PY
  done
}

run_side() {   # $1 name, $2 tree, $3 seeds, $4 levels
  echo "## $1: $2 ($(git -C "$2" log --oneline -1 2>/dev/null | cut -c1-60)), seeds 1..$3"
  echo
  echo "Paper cases (concat_bench; success asserts the dimension and joints of tests/concat):"
  echo
  "$2/build/tests/concat/concat_bench" --seeds "$3" $CASES | tee "$OUT/$1.cases" | sed 1d
  echo
  echo "Demo levels (foldspace concat LEVEL --seed S; success = exit 0):"
  echo
  levels_table "$2" "$3" "$4" | tee "$OUT/$1.levels"
  echo
}

echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%H:%M) UTC"
[ -n "$BASE" ] && run_side before "$(cd "$BASE" && pwd)" "$BASE_SEEDS" "$BASE_LEVELS"
run_side after "$HERE" "$SEEDS" "$LEVELS"
if [ -n "$BASE" ]; then
  echo "## ratio of CPU medians (before / after)"
  echo
  python3 - "$OUT" <<'PY'
import sys, os
d = sys.argv[1]
def cases(f):   # concat_bench rows: | case | fig | m | success | att | it | wall | CPU med / max | ...
    r = {}
    for l in open(f):
        c = [x.strip() for x in l.split('|')[1:-1]]
        if len(c) > 7 and c[0] not in ('case',) and not c[0].startswith('-'):
            r[c[0]] = float(c[7].split('/')[0])
    return r
def levels(f):
    r = {}
    for l in open(f):
        c = [x.strip() for x in l.split('|')[1:-1]]
        if len(c) > 4 and c[0] != 'level' and not c[0].startswith('-'):
            r[c[0] + ' ' + c[1]] = float(c[3])
    return r
for kind, fn in (('cases', cases), ('levels', levels)):
    b, a = fn(os.path.join(d, 'before.' + kind)), fn(os.path.join(d, 'after.' + kind))
    for k in a:
        if k in b:
            ratio = f'{b[k] / a[k]:.1f}x' if a[k] > 0.005 else '-'
            print(f'- {k}: {b[k]:.3f} -> {a[k]:.3f} s ({ratio})')
PY
fi
rm -rf "$OUT" "$LVOUT"
