#!/usr/bin/env bash
# Tier: regression (~3 s). `granular analyze SOURCE pdf|cwt` on the two kinds of signal source:
#  - a CSV file holding the paper's test signal (Fig. 19 a: a sine whose period steps from
#    0.02 s to 0.028 s at t = 1 s): the JSON ridge follows the period within 2 % away from the
#    step and the ends;
#  - an observable of a run's H5MD output (the top wall's P*_zz, component 2 of
#    wall_top/P_star_az): the Gaussian fit's mean is the summary's mean wall stress (the same
#    bins; no equilibration), and a vector observable without a component is refused.
# usage: cli_signal_test.sh <granular> <source dir>
set -euo pipefail
G="$1"; SRC="$2"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
awk 'BEGIN { print "time_s,value"; dt = 2e-4; ph = 0;
             for (k = 0; k < 10000; k++) { t = k * dt; printf "%.6f,%.9f\n", t, cos(ph);
                                            ph += 2 * 3.141592653589793 * dt / (t < 1 ? 0.02 : 0.028) } }' > "$d/sine.csv"
"$G" analyze "$d/sine.csv" cwt --period-min 0.01 --period-max 0.05 --periods 81 --json > "$d/cwt.json"
/usr/bin/python3 - "$d/cwt.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = 0
for t, p, c in zip(j["ridge_time"], j["ridge_period"], j["coi_period_s"]):
    if c < 0.05 or abs(t - 1.0) < 0.15:
        continue
    want = 0.02 if t < 1.0 else 0.028
    assert abs(p - want) <= 0.02 * want, (t, p, want)
    n += 1
assert n > 5000, n
assert len(j["modulus"]) == 81 and len(j["modulus"][0]) == len(j["times_s"])
PY
"$G" run "$SRC/data/scenes/bounded_fig10.toml" --set particles.count=1500 --set run.equilibration_strain=0 \
  --set run.duration_strain=10 --set output.wall_stress_interval_strain=0.1 --out "$d/r" --quiet > /dev/null
"$G" analyze "$d/r/observables.h5:wall_top/P_star_az[2]" pdf --json > "$d/pdf.json"
/usr/bin/python3 - "$d/pdf.json" "$d/r/summary.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
mu, ref = p["gaussian"]["mu"], s["walls"]["top"]["P_zz_star"]
assert abs(mu - ref) <= 1e-9 * abs(ref), (mu, ref)
assert p["samples"] == s["walls"]["bins"], (p["samples"], s["walls"]["bins"])
assert p["gaussian"]["ks_distance"] > 0 and p["exponential"]["ks_distance"] > 0
PY
! "$G" analyze "$d/r/observables.h5:wall_top/P_star_az" pdf 2> "$d/err.txt"
grep -q "choose one as wall_top/P_star_az\[k\]" "$d/err.txt"
# The trajectory file holds particles only (MDAnalysis reads it); the error points to the other file.
! "$G" analyze "$d/r/trajectory.h5:wall_top/P_star_az[2]" pdf 2> "$d/err.txt"
grep -q "give OUT/observables.h5:wall_top/P_star_az" "$d/err.txt"
