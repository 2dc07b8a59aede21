#!/usr/bin/env bash
# Side-by-side DEM throughput between rough walls: the toolkit (bounded_shear.toml) and
# LIGGGHTS 3.8 (in.bounded_shear), the same system, time step and thread/rank count,
# interleaved, REPEATS rounds per count; each run pre-shears 6 strain units and times 2000
# steps. Prints one line per run and the medians with their ratio.
# Usage: run_compare_bounded.sh GRANULAR_BINARY [REPEATS=3] [COUNTS="1 2"]
set -euo pipefail
bin=$(realpath "$1"); reps=${2:-3}; counts=${3:-"1 2"}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ours() {  # threads -> "particle_steps_per_s Z"
  "$bin" run "$here/bounded_shear.toml" --quiet --out "$tmp/run" --force --set dem.threads="$1" >/dev/null 2>&1
  /usr/bin/python3 - "$tmp/run/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
n = d["n_particles"]
steps = round(0.8682 / 20.0 / 2.1705e-5)
print("%.4g %.3f" % (n * steps / d["production_wall_time_s"], d["contact_number"]))
PY
}
for c in $counts; do
  : > "$tmp/o$c"; : > "$tmp/l$c"
  for r in $(seq 1 "$reps"); do
    read -r ps z < <(ours "$c")
    echo "toolkit threads=$c round=$r particle_steps_per_s=$ps Z=$z"; echo "$ps" >> "$tmp/o$c"
    line=$(bash "$here/run_bounded.sh" "$c" 2000)
    echo "liggghts $line"; echo "$line" | sed 's/.*particle_steps_per_s=\([^ ]*\).*/\1/' >> "$tmp/l$c"
  done
  /usr/bin/python3 - "$tmp/o$c" "$tmp/l$c" "$c" <<'PY'
import statistics, sys
o = [float(x) for x in open(sys.argv[1])]; l = [float(x) for x in open(sys.argv[2])]
mo, ml = statistics.median(o), statistics.median(l)
print("median threads/ranks=%s toolkit=%.4g liggghts=%.4g ratio=%.2f" % (sys.argv[3], mo, ml, mo / ml))
PY
done
