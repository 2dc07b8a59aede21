#!/usr/bin/env bash
# Interleaved DEM speed comparison, granular (bench_dem) against LAMMPS (in.bench_state), from the
# same sheared steady state: ours, LAMMPS, ours, LAMMPS, ... for each case (frictionless,
# Mindlin) and thread/rank count (1, 2), REPEATS times; prints one CSV row per run and a summary
# (median, min, max of particle-steps/s, the ratio of the medians, Z of the windows).
# Needs `lmp` (Debian 12 package lammps, 29 Sep 2021), mpirun for 2 ranks, a build with
# -DGRANULAR_BUILD_BENCHMARKS=ON, and the two state files made by dem_bench_state:
#   B=build/bench/benchmarks                                       # 1 thread: bit-reproducible
#   $B/dem_bench_state s_fl_0.5.txt none 0.5                       # FCC melt, frictionless, strain 0.5
#   $B/dem_bench_state STATE_NONE.txt none 0.5 s_fl_0.5.txt        # -> strain 1.0 (Z levels off ~0.115)
#   $B/dem_bench_state s_mi_1.3.txt mindlin 0.3 STATE_NONE.txt     # Mindlin, strain 1.0 -> 1.3
#   $B/dem_bench_state STATE_MINDLIN.txt mindlin 0.3 s_mi_1.3.txt  # -> 1.6 (Z ~2.6-3.3, ~3.2 at the end)
# Usage: run_compare.sh BUILD_DIR STATE_NONE STATE_MINDLIN [REPEATS] [THREADS...]
# Env: WINDOW (timed steps, 3000), RESHEAR (untimed steps before, 1000), CASES ("none mindlin").
set -euo pipefail
build=${1:?usage: run_compare.sh BUILD_DIR STATE_NONE STATE_MINDLIN [REPEATS] [THREADS...]}
st_none=${2:?state file (frictionless)}; st_mindlin=${3:?state file (Mindlin)}
repeats=${4:-3}; shift $(( $# < 4 ? $# : 4 )); threads_list=${*:-1 2}
window=${WINDOW:-3000}; reshear=${RESHEAR:-1000}; cases=${CASES:-none mindlin}
here=$(cd "$(dirname "$0")" && pwd)
command -v lmp >/dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 2; }
for f in "$st_none" "$st_mindlin"; do [ -r "$f" ] || { echo "missing state file $f" >&2; exit 2; }; done
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 "$here/state_to_lammps.py" "$st_none" "$tmp/none.data" >&2
/usr/bin/python3 "$here/state_to_lammps.py" "$st_mindlin" "$tmp/mindlin.data" >&2
n=$(awk '$1=="N"{print $2; exit}' "$st_none")
# others: processes of other users/jobs running (state R) just before the run, a hint of contention
others() { ps -eo stat=,pid=,comm= | awk -v me=$$ '$1 ~ /^R/ && $3 != "ps" && $3 != "awk" && $2 != me' | wc -l; }
{
echo "code,case,threads,rep,particle_steps_per_s,Z_start,Z_end,Z_mean,load1,others"
for case in $cases; do
  bench=BM_DemHertzFrictionless; [ "$case" = mindlin ] && bench=BM_DemHertzMindlin
  for t in $threads_list; do
    for rep in $(seq 1 "$repeats"); do
      load=$(cut -d' ' -f1 /proc/loadavg),$(others)
      GRANULAR_DEM_BENCH_STATE_NONE=$st_none GRANULAR_DEM_BENCH_STATE_MINDLIN=$st_mindlin \
      GRANULAR_DEM_BENCH_WINDOW=$window GRANULAR_DEM_BENCH_RESHEAR=$reshear OMP_NUM_THREADS=$t \
        "$build/benchmarks/bench_dem" --benchmark_filter="$bench/$t/" --benchmark_format=json \
        2>/dev/null > "$tmp/ours.json"
      /usr/bin/python3 - "$tmp/ours.json" "$case" "$t" "$rep" "$load" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["benchmarks"][0]
print(f"ours,{sys.argv[2]},{sys.argv[3]},{sys.argv[4]},{b['particle_steps_per_s']:.4g},"
      f"{b['Z_start']:.4f},{b['Z_end']:.4f},{b['Z']:.4f},{sys.argv[5]}")
PY
      load=$(cut -d' ' -f1 /proc/loadavg),$(others)
      launch=(lmp); [ "$t" -gt 1 ] && launch=(mpirun -np "$t" --allow-run-as-root --oversubscribe lmp)
      OMP_NUM_THREADS=1 "${launch[@]}" -in "$here/in.bench_state" -var data "$tmp/$case.data" \
        -var tang "$case" -var newt off -var reshear "$reshear" -var window "$window" \
        -log "$tmp/lmp.log" -screen none
      # "Loop time of T on P procs for S steps with N atoms" of the timed run (S = window)
      loop=$(awk -v w="$window" '/^Loop time of/ && $9==w {print $4}' "$tmp/lmp.log" | tail -1)
      z0=$(awk '/^ZSTART/{print $2}' "$tmp/lmp.log"); z1=$(awk '/^ZEND/{print $2}' "$tmp/lmp.log")
      awk -v T="$loop" -v n="$n" -v w="$window" -v c="$case" -v t="$t" -v r="$rep" -v a="$z0" \
          -v b="$z1" -v l="$load" \
          'BEGIN{printf "lammps,%s,%s,%s,%.4g,%.4f,%.4f,%.4f,%s\n", c, t, r, n*w/T, a, b, (a+b)/2, l}'
    done
  done
done
} | tee "$tmp/rows.csv"
/usr/bin/python3 - "$tmp/rows.csv" <<'PY'
# summary
import csv, statistics as st, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = sorted({(r["case"], r["threads"]) for r in rows}, key=lambda k: (k[0], int(k[1])))
print("\ncase,threads,ours_median,ours_min,ours_max,lammps_median,lammps_min,lammps_max,ratio,Z_ours,Z_lammps")
for c, t in keys:
    def pick(code):
        s = [r for r in rows if r["code"] == code and r["case"] == c and r["threads"] == t]
        v = [float(r["particle_steps_per_s"]) for r in s]
        return v, st.median(float(r["Z_mean"]) for r in s)
    o, zo = pick("ours"); l, zl = pick("lammps")
    print(f"{c},{t},{st.median(o):.3g},{min(o):.3g},{max(o):.3g},{st.median(l):.3g},{min(l):.3g},"
          f"{max(l):.3g},{st.median(o)/st.median(l):.2f},{zo:.3f},{zl:.3f}")
PY
