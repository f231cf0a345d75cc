#!/usr/bin/env bash
# run_fuzz.sh [SECONDS] [TARGETS...] - build the libFuzzer harnesses (clang, ASan + UBSan, FS_FUZZ=ON)
# in build-fuzz/ and run each for SECONDS (default 60) on a corpus seeded from content/ and the tests.
# Exits non-zero on any finding (crash, leak, timeout, out-of-memory); the reproducer is left in
# build-fuzz/findings/. Prints executions and coverage per harness. docs/hardening.md has the longer run.
set -uo pipefail
cd "$(dirname "$0")/../.."
SECS=${1:-60}; shift || true
TARGETS=${*:-level level_roundtrip gltf exr script import}
B=${FS_FUZZ_BUILD:-build-fuzz}
command -v clang >/dev/null || { echo "run_fuzz: clang missing (apt-get install -y clang libclang-rt-14-dev)"; exit 1; }
if [ ! -f "$B/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$B" -G Ninja -DFS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$B.configure.log" 2>&1 ||
    { cat "$B.configure.log"; exit 1; }
fi
cmake --build "$B" -j "$(nproc)" --target fuzz_exr_seeds $(for t in $TARGETS; do echo fuzz_$t; done) || exit 1

seed() {   # seed NAME FILES...: a fresh corpus folder per harness (the run's own findings stay out of git)
  local d=$B/corpus/$1; shift; mkdir -p "$d"; for f in "$@"; do [ -f "$f" ] && cp -n "$f" "$d/"; done; echo "$d"
}
mkdir -p "$B/findings" "$B/seeds_exr"
"$B/tests/fuzz/fuzz_exr_seeds" "$B/seeds_exr" || exit 1
status=0
for t in $TARGETS; do
  case $t in
    level|level_roundtrip) c=$(seed $t content/levels/*.json tests/level/good/*.json tests/level/bad/*.json) ;;
    gltf) c=$(seed $t tests/asset/data/*.gltf content/meshes/*.glb) ;;
    exr) c=$(seed $t "$B"/seeds_exr/*.exr tests/fuzz/seeds/exr/*) ;;
    script) c=$(seed $t tests/nav/scripts/*.txt) ;;
    import) c=$(seed $t content/gltf/*.glb tests/import/*.gltf tests/import/bad/*.gltf) ;;
    *) echo "run_fuzz: unknown harness $t"; exit 2 ;;
  esac
  dict=""; [ -f tests/fuzz/$t.dict ] && dict="-dict=tests/fuzz/$t.dict"
  log=$B/fuzz_$t.log
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$B/tests/fuzz/fuzz_$t" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -max_len=1048576 \
      -artifact_prefix="$B/findings/${t}_" -print_final_stats=1 $dict "$c" > "$log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  if [ $rc -ne 0 ]; then
    echo "FINDING in fuzz_$t (exit $rc): see $log and $B/findings/"; tail -30 "$log"; status=1
  else
    echo "fuzz_$t: ${SECS}s, ${runs:-?} executions, $cov, no finding"
  fi
done
exit $status
