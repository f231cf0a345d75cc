#!/bin/bash
# bench/cut_render.sh BASE_BIN NEW_BIN [ROUNDS]: ms per frame (GPU timestamps and CPU time of the
# lavapipe threads; 320x180, 3 frames) of bench_torus3 and bench_lattice and their cut levels
# (foldspace concat --seed 1, written to /tmp), the two binaries alternated; run from the repository root.
B=$1; N=$2; R=${3:-2}
for l in bench_torus3 bench_lattice; do
  [ -f /tmp/cut_render_${l}_cut.json ] || $N concat content/levels/$l.json -o /tmp/cut_render_${l}_cut.json --seed 1 --quiet
done
for r in $(seq $R); do
  for lv in content/levels/bench_torus3.json /tmp/cut_render_bench_torus3_cut.json content/levels/bench_lattice.json /tmp/cut_render_bench_lattice_cut.json; do
    for bin in $B $N; do
      out=$(nice $bin bench $lv --size 320x180 --frames 3 --ref-frames 0 2>&1)
      ms=$(echo "$out" | grep -o "gpu: [0-9.]* ms/frame" | grep -o "[0-9.]*" | head -1)
      cpu=$(echo "$out" | grep -o "cpu: [0-9.]* ms/frame" | grep -o "[0-9.]*" | head -1)
      st=$(echo "$out" | grep -o "[0-9.]* steps/ray" | head -1)
      echo "round $r $(basename $lv) $( [ $bin = $B ] && echo base || echo new ) gpu_ms $ms cpu_ms $cpu $st"
    done
  done
done
