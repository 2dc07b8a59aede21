#!/usr/bin/env bash
# Whole-run scaling of the event-driven engine in N, one window: `granular run` of the default
# scene (smooth glass, e(Vn) with e0 = 0.93, Lees-Edwards, phi = 0.4) with N = 10^3 ... 10^6,
# EQUIL + STRAIN strain units, a frame and a checkpoint every 0.5 strain, so that the timed
# loop and the memory peak include the output writers, and the peak includes the initial
# (FCC melt) stage. With two binaries the runs alternate (new, old) at each N.
# Prints per run: events/s and ns/event of the production loop, the transit share of events,
# the initial stage's wall time, and the peak resident set (GNU time, %M) per particle; the
# resident set of a process with N = 10^3 (about 21 MB: code, libraries) is in the first row.
# Usage: benchmarks/edmd_scaling_run.sh [granular] [old granular] [Ns ...]
# Env: EQUIL (0.5), STRAIN (1).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
new="${1:-$here/build/release/granular}"; old="${2:-}"
shift $(( $# < 2 ? $# : 2 )); ns=${*:-1000 10000 100000 1000000}
equil=${EQUIL:-0.5}; strain=${STRAIN:-1}
py=/usr/bin/python3
command -v /usr/bin/time >/dev/null || { echo "needs GNU time (/usr/bin/time, Debian package time)" >&2; exit 2; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
printf "%-8s %-10s %12s %10s %9s %9s %14s\n" binary N events/s ns/event transits init_s peak_RSS_B/N
for n in $ns; do
  for bin in "$new" ${old:+"$old"}; do
    out="$tmp/run"; rm -rf "$out"
    /usr/bin/time -f "%M" -o "$tmp/rss" "$bin" run "$here/data/scenes/default.toml" --quiet \
      --set particles.count="$n" --set run.equilibration_strain="$equil" \
      --set run.duration_strain="$strain" --set output.sample_interval_strain=0.5 \
      --set output.snapshot_interval_strain=0.5 --set output.checkpoint_interval_strain=0.5 \
      --out "$out" > /dev/null
    label=new; [ "$bin" = "$old" ] && label=old
    "$py" - "$out/summary.json" "$n" "$label" "$(tail -1 "$tmp/rss")" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); n = int(sys.argv[2]); rss_kb = float(sys.argv[4])
ev = s["production_events_per_second"]
print(f"{sys.argv[3]:<8} {n:<10d} {ev:12.4g} {1e9 / ev:10.0f} {s['cell_crossings'] / s['events']:9.3f} "
      f"{s['init_wall_time_s']:9.2f} {rss_kb * 1024 / n:14.0f}")
PY
  done
done
