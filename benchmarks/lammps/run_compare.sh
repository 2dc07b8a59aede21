#!/usr/bin/env bash
# Runs the LAMMPS decks and bench_dem on one thread and prints the throughput ratio
# (granular / LAMMPS, particle-steps per second). Needs `lmp` on PATH (Debian package lammps)
# and a build with -DGRANULAR_BUILD_BENCHMARKS=ON. Usage: run_compare.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: run_compare.sh BUILD_DIR}
here=$(cd "$(dirname "$0")" && pwd)
command -v lmp >/dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 2; }
for case in hertz_frictionless hertz_mindlin; do
  log=$(mktemp)
  OMP_NUM_THREADS=1 lmp -in "$here/in.$case" -log "$log" >/dev/null
  # Loop time of the last run (10000 steps).
  line=$(grep 'Loop time of' "$log" | tail -1)   # "Loop time of T on 1 procs for S steps with N atoms"
  lammps=$(echo "$line" | awk '{print $12*$9/$4}')
  bench=BM_DemHertzFrictionless
  [ "$case" = hertz_mindlin ] && bench=BM_DemHertzMindlin
  ours=$("$build/benchmarks/bench_dem" --benchmark_filter="$bench/1/" --benchmark_format=json 2>/dev/null |
         /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmarks"][0]["particle_steps_per_s"])')
  echo "$case: LAMMPS $lammps particle-steps/s, granular $ours, ratio $(awk -v a="$ours" -v b="$lammps" 'BEGIN{print a/b}')"
  rm -f "$log"
done
