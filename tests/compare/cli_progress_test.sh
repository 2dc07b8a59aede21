#!/usr/bin/env bash
# Tier: unit. Progress lines of `granular run` show the temperature of the last sample during
# equilibration too (they showed T* 0 until production began).
# Usage: cli_progress_test.sh GRANULAR SOURCE_DIR
set -euo pipefail
G=$1
SRC=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$G" run "$SRC/data/scenes/default.toml" --set particles.count=500 \
  --set run.equilibration_strain=30 --set run.duration_strain=5 \
  --set output.sample_interval_strain=0.1 --set 'output.progress_interval="0.001 s"' \
  --out "$work/a" >/dev/null 2>"$work/err"
lines=$(grep -c ' equil ' "$work/err" || true)
[ "$lines" -ge 3 ] || { echo "expected progress lines during equilibration, got $lines"; cat "$work/err"; exit 1; }
if grep ' equil ' "$work/err" | grep -q 'T\* 0 '; then
  echo "a progress line during equilibration shows T* 0:"; grep ' equil ' "$work/err" | head -3; exit 1
fi
echo "cli_progress_test: passed ($lines equilibration lines)"
