#!/usr/bin/env bash
# Whole-run benchmark of the event-driven engine: `granular run` on the issue's workload
# (N = 10^4 smooth spheres, constant e = 0.93, Lees-Edwards) at phi = 0.2, 0.4, 0.56.
# Prints the median of REPEATS runs of collisions/s and events/s (whole loop, incl. sampling).
# Usage: benchmarks/edmd_whole_run.sh [path/to/granular] [REPEATS] [STRAIN]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/release/granular}"
repeats="${2:-3}"
strain="${3:-10}"
py=/usr/bin/python3
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf "%-6s %14s %14s %10s %10s\n" phi collisions/s events/s crossings T*
for phi in 0.20 0.40 0.56; do
  for r in $(seq "$repeats"); do
    "$bin" run "$here/data/scenes/default.toml" --quiet \
      --set particles.solid_fraction=$phi --set collision.restitution='"constant"' \
      --set collision.e=0.93 --set run.equilibration_strain=5 --set run.duration_strain="$strain" \
      --set output.snapshot_interval_strain=0 --set output.checkpoint_interval_strain=0 \
      --out "$tmp/$phi-$r" > /dev/null
  done
  "$py" - "$tmp" "$phi" "$repeats" <<'PY'
import json, statistics, sys
tmp, phi, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
runs = [json.load(open(f"{tmp}/{phi}-{r}/summary.json")) for r in range(1, n + 1)]
med = lambda k: statistics.median(x[k] for x in runs)
cross = statistics.median(x["cell_crossings"] / x["events"] for x in runs)
print(f"{phi:<6} {med('collisions_per_second'):14.4g} {med('events_per_second'):14.4g} {cross:10.3f} {med('T_star'):10.4g}")
PY
done
rm -rf "$tmp"
