#!/usr/bin/env bash
# Bounded shear against Lees-Edwards at the same N and phi (issue goal: walls cost at most 1.5x
# per collision, gravity on or off). N = 10^4 smooth spheres, constant e = 0.93, gamma_dot =
# 2 1/s, sigma = 4.8 mm, a cubic box; between walls phi counts the wall particles (walls at
# -+V_w, sites 0.1 sigma jittered); with gravity sigma gamma_dot^2 / g = 0.5 (as in Fig. 20)
# and the TC model at 0.01 time units. Each case runs 20 strain units to a steady state and
# then a timed window of STRAIN strain units; collisions/s counts grain pairs and grain-wall
# collisions of the production window (summary key production_collisions_per_second).
# The cases alternate within each repeat (a shared machine drifts); medians of REPEATS.
# Usage: benchmarks/edmd_bounded.sh [path/to/granular] [REPEATS] [STRAIN] [PHI]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build/release/granular}"
repeats="${2:-3}"
strain="${3:-20}"
phi="${4:-0.40}"
py=/usr/bin/python3
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
common=(--quiet --set particles.solid_fraction=$phi --set collision.restitution='"constant"'
        --set collision.e=0.93 --set run.equilibration_strain=20 --set run.duration_strain="$strain"
        --set output.snapshot_interval_strain=0 --set output.checkpoint_interval_strain=0)
walls=(--set boundary.type='"walls"' --set boundary.shear_rate='"2 1/s"'
       --set initial.melt_collisions_per_particle=10)
for r in $(seq "$repeats"); do
  taskset -c 1 "$bin" run "$here/data/scenes/default.toml" "${common[@]}" --out "$tmp/le-$r" >/dev/null
  taskset -c 1 "$bin" run "$here/data/scenes/default.toml" "${common[@]}" "${walls[@]}" \
    --out "$tmp/walls-$r" >/dev/null
  taskset -c 1 "$bin" run "$here/data/scenes/default.toml" "${common[@]}" "${walls[@]}" \
    --set gravity='"0.0384 m/s^2"' --set collision.tc='"5 ms"' --out "$tmp/gravity-$r" >/dev/null
done
"$py" - "$tmp" "$repeats" <<'PY'
import json, statistics, sys
tmp, n = sys.argv[1], int(sys.argv[2])
rows = {}
for case in ("le", "walls", "gravity"):
    runs = [json.load(open(f"{tmp}/{case}-{r}/summary.json")) for r in range(1, n + 1)]
    rows[case] = runs
med = lambda runs, k: statistics.median(x[k] for x in runs)
base = med(rows["le"], "production_collisions_per_second")
print(f"{'case':8} {'collisions/s':>13} {'ns/collision':>13} {'vs LE':>7} {'wall coll %':>11} {'T*':>8}")
for case, runs in rows.items():
    c = med(runs, "production_collisions_per_second")
    frac = statistics.median(x.get("wall_collisions", 0) / max(1, x["collisions"] + x.get("wall_collisions", 0)) for x in runs)
    print(f"{case:8} {c:13.4g} {1e9 / c:13.1f} {base / c:7.2f} {100 * frac:11.2f} {med(runs, 'T_star'):8.4g}")
print("per-repeat collisions/s:", {k: [round(x['production_collisions_per_second']) for x in v] for k, v in rows.items()})
PY
