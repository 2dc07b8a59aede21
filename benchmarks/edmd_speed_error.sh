#!/usr/bin/env bash
# Speed against error of the event-driven engine: the wall time a run needs to measure T* and
# D_z* to a given standard error, against N and phi. Each case is the default scene (smooth
# glass beads, e(Vn) with e0 = 0.93, Lees-Edwards) after 20 strain units of equilibration, with
# PROD strain units of production sampled every 0.05 strain (T*, blocking-analysis errors) and
# trajectory frames every 0.5 strain (D_z* from `granular analyze msd`). The statistical error
# falls as 1/sqrt(run length), so one run gives the error constant s1 = err * sqrt(strain) and
# the wall time to a relative error eps is  t(eps) = (wall s per strain) * (s1 / (eps * value))^2.
# Writes one JSON line per case to OUT (default: stdout table only).
# Usage: benchmarks/edmd_speed_error.sh [path/to/granular] [PROD] [OUT.jsonl] [N list] [phi list]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/release/granular}"
prod="${2:-100}"
out="${3:-}"
ns="${4:-1000 10000}"
phis="${5:-0.20 0.40 0.56}"
py=/usr/bin/python3
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for n in $ns; do
  for phi in $phis; do
    d="$tmp/$n-$phi"
    "$bin" run "$here/data/scenes/default.toml" --quiet \
      --set particles.count="$n" --set particles.solid_fraction="$phi" \
      --set run.equilibration_strain=20 --set run.duration_strain="$prod" \
      --set output.sample_interval_strain=0.05 --set output.snapshot_interval_strain=0.5 \
      --set output.checkpoint_interval_strain=0 --out "$d" 2> "$d.err" > /dev/null
    "$bin" analyze "$d/trajectory.h5" msd --json > "$d/msd.json"
    "$py" - "$d" "$n" "$phi" "$out" <<'PY'
import json, math, sys
d, n, phi, out = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
s = json.load(open(f"{d}/summary.json"))
m = json.load(open(f"{d}/msd.json"))
strain = s["production_time_star"]
wall = s["production_wall_time_s"]
row = {"N": n, "phi": phi, "strain": strain, "wall_s": wall, "wall_s_per_strain": wall / strain,
       "collisions_per_second": s["production_collisions_per_second"],
       "T_star": s["T_star"], "T_star_err": s["T_star_err"],
       "T_converged": s["error_analysis"]["quantities"]["T_star"]["converged"],
       "T_neff": s["error_analysis"]["quantities"]["T_star"]["effective_samples"],
       "code_version": s["code_version"]}
dz = m.get("D_star_z", {})
if dz.get("found"):
    row.update(D_z=dz["value"], D_z_err=dz["block_error"], D_converged=dz.get("block_error_converged"))
for key, err in (("T", row["T_star_err"] / row["T_star"]),
                 ("D", row.get("D_z_err", float("nan")) / row.get("D_z", float("nan")))):
    s1 = err * math.sqrt(strain)  # relative error after one strain unit
    row[f"{key}_rel_err_1strain"] = s1
    for eps in (0.01, 0.001):
        row[f"{key}_wall_s_to_{eps}"] = row["wall_s_per_strain"] * (s1 / eps) ** 2
print(f"N {n:>6} phi {phi:.2f}: {row['collisions_per_second']:.3g} coll/s, T* {row['T_star']:.4f} +- "
      f"{row['T_star_err']:.2g} ({'ok' if row['T_converged'] else 'short'}), D_z* "
      f"{row.get('D_z', float('nan')):.4g} +- {row.get('D_z_err', float('nan')):.2g}; wall to 0.1 %: "
      f"T* {row['T_wall_s_to_0.001']:.3g} s, D_z* {row['D_wall_s_to_0.001']:.3g} s")
if out:
    with open(out, "a") as f:
        f.write(json.dumps(row) + "\n")
PY
  done
done
