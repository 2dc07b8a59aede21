#!/usr/bin/env bash
# Runs in.bounded_shear (LIGGGHTS 3.8, Debian package `liggghts`) once and prints one line:
#   ranks=R N=<grains> dt=<s> nsteps=<timed steps> seconds=<Loop time of the timed run>
#   particle_steps_per_s=<N*nsteps/seconds> Z=<2 x grain-grain contacts / N after the window>
#   Z_start=<the same before the window>
# Usage: run_bounded.sh [RANKS] [NSTEPS] [NAME=VALUE ...]
#   RANKS   MPI ranks (1: plain `liggghts`, more: mpirun), default 1
#   NSTEPS  steps in the timed window, default 2000
#   NAME=VALUE  any other deck variable, passed as -var NAME VALUE (e.g. preshear=0.5 N=5000)
# Env: LOG=path keeps the LIGGGHTS log there (otherwise a temporary file, removed at exit).
# (Screen output goes to a temporary file: this build crashes with `-screen none`.)
set -euo pipefail
ranks=${1:-1}
nsteps=${2:-2000}
shift $(( $# < 2 ? $# : 2 ))
here=$(cd "$(dirname "$0")" && pwd)
command -v liggghts >/dev/null || { echo "liggghts not found: apt-get install -y liggghts" >&2; exit 2; }
vars=(-var nsteps "$nsteps")
for kv in "$@"; do
  [[ $kv == *=* ]] || { echo "expected NAME=VALUE, got '$kv'" >&2; exit 2; }
  vars+=(-var "${kv%%=*}" "${kv#*=}")
done
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
log=${LOG:-$tmp/log.liggghts}
launch=(liggghts)
if [ "$ranks" -gt 1 ]; then
  launch=(mpirun -np "$ranks")
  [ "$(id -u)" = 0 ] && launch+=(--allow-run-as-root)
  launch+=(liggghts)
fi
if ! OMP_NUM_THREADS=1 "${launch[@]}" -in "$here/in.bounded_shear" "${vars[@]}" -echo none -screen "$tmp/screen" \
     -log "$log" > "$tmp/stdout" 2>&1; then
  echo "LIGGGHTS failed; last lines of the log ($log):" >&2
  tail -n 20 "$log" >&2 || cat "$tmp/stdout" >&2
  exit 1
fi
# "Loop time of T on P procs for S steps with A atoms" of the run between the window markers
read -r secs procs steps < <(awk '/^BENCH window start/{w=1} /^BENCH window end/{w=0}
  w && /^Loop time of/ {print $4, $6, $9}' "$log")
n=$(awk '/^BENCH zend/{for(i=1;i<=NF;i++) if($i ~ /^ng=/){sub("ng=","",$i); print $i}}' "$log")
z=$(awk '/^BENCH zend/{for(i=1;i<=NF;i++) if($i ~ /^Z=/){sub("Z=","",$i); print $i}}' "$log")
z0=$(awk '/^BENCH zstart/{for(i=1;i<=NF;i++) if($i ~ /^Z=/){sub("Z=","",$i); print $i}}' "$log")
dt=$(awk '/^BENCH timing/{for(i=1;i<=NF;i++) if($i ~ /^dt=/){sub("dt=","",$i); print $i}}' "$log")
[ -n "${secs:-}" ] && [ -n "$n" ] || { echo "could not parse $log" >&2; exit 1; }
[ "$procs" = "$ranks" ] || echo "warning: LIGGGHTS ran on $procs procs, asked for $ranks" >&2
awk -v r="$ranks" -v n="$n" -v dt="$dt" -v s="$steps" -v t="$secs" -v z="$z" -v z0="$z0" 'BEGIN{
  printf "ranks=%s N=%s dt=%.6g nsteps=%s seconds=%.4g particle_steps_per_s=%.4g Z=%.4f Z_start=%.4f\n",
         r, n, dt, s, t, n*s/t, z, z0}'
