#!/usr/bin/env bash
# Tier: regression. Real signals against the `granular` binary (issue 10, items 1 and 4):
#  - a run stopped by SIGINT or SIGTERM at an arbitrary moment and resumed ends with the same
#    final checkpoint, bit for bit, as the same run uninterrupted;
#  - a signal during the initial state's melt stage ends the process within about a second.
# Usage: cli_signal_test.sh GRANULAR SOURCE_DIR
set -euo pipefail
G=$1
SRC=$2
PY=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
S=$SRC/data/scenes/default.toml
# About 4 s of run time at 1e6 collisions/s: long enough to be interrupted part-way.
CK=(--set particles.count=1000 --set particles.solid_fraction=0.3 --set run.equilibration_strain=2
    --set run.duration_strain=250 --set output.checkpoint_interval_strain=100
    --set output.snapshot_interval_strain=0 --set output.progress_interval='"60 s"')

"$G" run "$S" "${CK[@]}" --out "$work/a" --quiet
for sig in INT TERM; do
  rc=0
  timeout --preserve-status -s "$sig" 1.5 "$G" run "$S" "${CK[@]}" --out "$work/b_$sig" --quiet || rc=$?
  if [ "$rc" -ne 130 ]; then
    echo "SIG$sig: exit code $rc, expected 130 (interrupted, checkpoint written)"; exit 1
  fi
  "$G" run --resume "$work/b_$sig/checkpoint.h5" --out "$work/b_$sig" --quiet
  "$PY" - "$work/a/checkpoint.h5" "$work/b_$sig/checkpoint.h5" <<'PYEOF'
import sys, h5py, numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
names = []
a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
bad = []
for n in names:
    if "wall_time" in n or n.startswith("meta") or n.endswith("driver.segments"):
        continue
    x, y = a[n][()], b[n][()]
    if isinstance(x, np.ndarray):
        same = x.shape == y.shape and x.tobytes() == y.tobytes()
    else:
        same = x == y
    if not same:
        bad.append(n)
if bad or len(names) < 10:
    sys.exit(f"checkpoints differ in {bad[:10]} ({len(names)} datasets)")
print(f"same final checkpoint: {len(names)} datasets")
PYEOF
done

# Item 4: a signal during a long melt stage stops the process within about a second.
start=$(date +%s.%N)
rc=0
timeout --preserve-status -s INT 1 "$G" run "$S" --set particles.count=20000 \
  --set initial.melt_collisions_per_particle=2000 --quiet 2>"$work/melt.err" || rc=$?
elapsed=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
cat "$work/melt.err"
[ "$rc" -eq 130 ] || { echo "melt stage: exit code $rc, expected 130"; exit 1; }
grep -q "melt stage" "$work/melt.err" || { echo "melt stage: no message naming the stage"; exit 1; }
if awk -v e="$elapsed" 'BEGIN { exit !(e > 3) }'; then
  echo "melt stage: the process took $elapsed s to stop after a signal at 1 s"; exit 1
fi
echo "cli_signal_test: passed"
