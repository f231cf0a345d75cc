#!/usr/bin/env bash
# cli_harden.sh FOLDSPACE CONTENT SCRATCH - the command-line reproductions of issue 14: each must exit
# with the stated status and message, and nothing it refuses may be replaced.
set -u
FS=$1; CONTENT=$2; T=$3
rm -rf "$T"; mkdir -p "$T"
fails=0
L=$CONTENT/levels/bench_torus3.json
# expect RC SUBSTRING -- command...
expect() {
  local rc=$1 want=$2; shift 2; [ "$1" = "--" ] && shift
  local out got
  out=$("$@" 2>&1); got=$?
  if [ "$got" != "$rc" ] || ! grep -qF -- "$want" <<<"$out"; then
    echo "FAIL: $* -> rc $got (want $rc), output:"; echo "$out" | head -5; echo "  (wanted: $want)"; fails=$((fails+1))
  else
    echo "ok: $*"
  fi
}
no_echo() {   # the output must not contain the bytes of a refused file
  local bad=$1; shift; local out; out=$("$@" 2>&1)
  if grep -qF -- "$bad" <<<"$out"; then echo "FAIL: $* echoes \"$bad\""; fails=$((fails+1)); else echo "ok (no echo): $*"; fi
}

expect 2 "FS_LEVEL_MAX_CROSSINGS (4096)" -- "$FS" render "$L" --max-crossings 100000 --max-distance 1e308 -q
expect 2 "over the limit 1e9" -- "$FS" render "$L" --max-distance 1e308 -q
expect 2 "wants WxH" -- "$FS" render "$L" --size 64x36garbage -q
expect 2 "1..16384 (the image limit)" -- "$FS" render "$L" --size 100000x100000 -q
expect 2 "not inside polytope" -- "$FS" render "$L" --camera cell:9,9,9:1,1,1 -q
expect 2 "with numbers" -- "$FS" render "$L" --camera cell:nan,1,1:1,1,1 -q
expect 1 "a character device" -- "$FS" render "$L" -o /dev/full -q
expect 1 "a character device" -- "$FS" render "$L" -o /dev/null -q
[ -c /dev/null ] && [ -c /dev/full ] || { echo "FAIL: a device node was replaced"; fails=$((fails+1)); }
mkfifo "$T/fifo.png"
expect 1 "a FIFO" -- "$FS" render "$L" -o "$T/fifo.png" -q
mkdir "$T/dir.png"
expect 1 "a folder" -- "$FS" render "$L" -o "$T/dir.png" -q
expect 1 "output folder" -- "$FS" render "$L" -o "$T/no/such/dir/x.png" -q
expect 1 "output folder" -- "$FS" render "$L" --mode path --exr "$T/no/x.exr" -o "$T/ok.png" -q
echo keep > "$T/ro.png"; chmod 444 "$T/ro.png"
expect 1 "read-only" -- "$FS" render "$L" -o "$T/ro.png" -q --size 16x9
[ "$(cat "$T/ro.png")" = keep ] || { echo "FAIL: the read-only file was replaced"; fails=$((fails+1)); }
expect 0 "$T/ro.png" -- "$FS" render "$L" -o "$T/ro.png" -q --size 16x9 --force
[ "$(head -c 4 "$T/ro.png" | tail -c 3)" = PNG ] || { echo "FAIL: --force did not write the PNG"; fails=$((fails+1)); }

# path: points outside the room and NaN
R=$CONTENT/levels/red_blue.json
expect 2 "not inside room" -- "$FS" path "$R" --from red:100,1,1 --to red:1,1,1 --quiet
expect 2 "ROOM:x,y,z" -- "$FS" path "$R" --from red:nan,1,1 --to red:1,1,1 --quiet
expect 2 "FS_NAV_GRAPH_MAX_NODES" -- "$FS" path "$R" --from red:1,1,1 --to red:2,2,1 --cell 1e-6 --quiet
# concat: a 60 KB chain of 512 boxes is refused before its dense system is allocated
python3 - "$T/chain.json" <<'PY'
import json, sys
K = 512
lvl = {"format": "foldspace-level/1", "manifold_dim": 3, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
       "polytopes": [{"name": "b%d" % i, "box": [2, 2, 2], "material": "m"} for i in range(K)],
       "doors": [{"a": {"polytope": "b%d" % i, "facet": 1}, "b": {"polytope": "b%d" % (i + 1), "facet": 0}} for i in range(K - 1)],
       "camera": {"polytope": "b0", "position": [1, 1, 1], "look_at": [2, 1.2, 1.1]}}
open(sys.argv[1], "w").write(json.dumps(lvl))
PY
expect 1 "FS_CONCAT_MAX_SYSTEM_BYTES" -- "$FS" concat "$T/chain.json" -o "$T/chain_out.json" --quiet
[ ! -e "$T/chain_out.json" ] || { echo "FAIL: concat wrote a refused level"; fails=$((fails+1)); }
# play: the script reproductions and the tick rate
printf 'foldspace-input/1 60\n0 0 0 0 0 0\n1 0 0 0 0 0 x2147483647\n' > "$T/s.txt"
expect 2 "FS_NAV_SCRIPT_MAX_TICKS" -- "$FS" play "$R" --headless --replay "$T/s.txt"
printf 'foldspace-input/1 60\n0 0 0 0 0 0 x99999999\n' > "$T/bomb.txt"
expect 2 "FS_NAV_SCRIPT_MAX_TICKS" -- "$FS" play "$R" --headless --replay "$T/bomb.txt"
printf 'foldspace-input/1 1e-300\n0 0 0 0 0 0\n' > "$T/slow.txt"
expect 2 "expected 1..10000" -- "$FS" play "$R" --headless --replay "$T/slow.txt"
expect 2 "--tick-rate in [1, 1000]" -- "$FS" play "$R" --headless --max-frames 2 --tick-rate 1e-300

# mesh files: absolute, climbing out, and no bytes of a refused file in the message
mk_level() {
  cat > "$1" <<JSON
{"format":"foldspace-level/1","manifold_dim":3,"materials":{"m":{"diffuse":[0.5,0.5,0.5]}},
 "polytopes":[{"name":"r","box":[4,4,3],"material":"m","objects":[{"type":"mesh","material":"m","file":"$2"}]}],
 "doors":[],"camera":{"polytope":"r","position":[1,1,1.5],"view":[1,0,0],"up":[0,0,1],"fov":60}}
JSON
}
mkdir -p "$T/lv"; echo "a content root for this test" > "$T/.foldspace-root"
mk_level "$T/lv/abs.json" /etc/passwd
expect 1 "is absolute" -- "$FS" validate "$T/lv/abs.json"
no_echo "root:x:" "$FS" validate "$T/lv/abs.json"
mk_level "$T/lv/climb.json" ../../../../../../../../etc/passwd
expect 1 "outside the content root" -- "$FS" validate "$T/lv/climb.json"
no_echo "root:x:" "$FS" validate "$T/lv/climb.json"
printf 'root:x:0:0:root:/root:/bin/bash\n' > "$T/lv/secret.glb"
mk_level "$T/lv/secret.json" secret.glb
expect 1 "not glTF" -- "$FS" validate "$T/lv/secret.json"
no_echo "root:x:" "$FS" validate "$T/lv/secret.json"
# --content narrows the root: the shipped mesh level is refused inside a root that lacks its meshes
expect 1 "outside the content root" -- "$FS" validate --content "$CONTENT/levels" "$CONTENT/levels/pillared.json"
expect 0 "ok" -- "$FS" validate --content "$CONTENT" "$CONTENT/levels/pillared.json"


# --content DIR on every command that reads a level: a root without the level's sky maps refuses them
# (seasons.json names ../skies/*.exr), a root that is no folder is refused before the level is read
S=$CONTENT/levels/seasons.json
expect 1 "sky map refused" -- "$FS" validate --content "$CONTENT/levels" "$S"
expect 0 "ok" -- "$FS" validate --content "$CONTENT" "$S"
expect 1 "outside the content root" -- "$FS" render "$S" --content "$CONTENT/levels" -o "$T/c.png" -q
expect 1 "outside the content root" -- "$FS" bench "$S" --content "$CONTENT/levels" --frames 1 --ref-frames 0
expect 2 "outside the content root" -- "$FS" path "$S" --content "$CONTENT/levels" --from a:1,1,1 --to a:1,1,1 --quiet
expect 2 "outside the content root" -- "$FS" play "$S" --content "$CONTENT/levels" --headless --max-frames 1 --quiet
expect 1 "outside the content root" -- "$FS" concat "$S" --content "$CONTENT/levels" -o "$T/c.json" --quiet
for cmd in validate render bench path play concat; do
  case $cmd in
    validate) args=() ;;
    render) args=(-o "$T/c.png" -q) ;;
    bench) args=(--frames 1 --ref-frames 0) ;;
    path) args=(--from red:1,1,1 --to red:1,1,1 --quiet) ;;
    play) args=(--headless --max-frames 1 --quiet) ;;
    concat) args=(-o "$T/c.json" --quiet) ;;
  esac
  out=$("$FS" $cmd "$R" --content "$T/no_such_root" "${args[@]}" 2>&1); rc=$?
  if [ "$rc" = 0 ] || ! grep -qF 'content root' <<<"$out"; then
    echo "FAIL: $cmd --content missing folder -> rc $rc: $(head -2 <<<"$out")"; fails=$((fails+1))
  else echo "ok: $cmd --content $T/no_such_root refused"; fi
done
expect 0 "cost 1.41421" -- "$FS" path "$R" --content "$CONTENT" --from red:1,1,1 --to red:2,2,1
[ ! -e "$T/c.png" ] && [ ! -e "$T/c.json" ] || { echo "FAIL: a refused command wrote its output"; fails=$((fails+1)); }

echo "$fails failure(s)"
[ "$fails" = 0 ]
