#!/usr/bin/env bash
# Installs the toolkit from BUILD into a scratch prefix, builds tests/downstream against it, and
# checks that the downstream program's T* equals the installed `granular theory` value exactly and
# that the installed program finds its validation cases (share/granular).
# Usage: run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cmake --install "$build" --prefix "$d/prefix" > "$d/install.log"
test -f "$d/prefix/lib/cmake/granular/granularConfig.cmake"
test -x "$d/prefix/bin/granular"
cmake -S "$src/tests/downstream" -B "$d/b" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$d/prefix" > "$d/configure.log"
cmake --build "$d/b" > "$d/build.log"
"$d/b/downstream" 0.4 0.93 > "$d/out.txt"
"$d/prefix/bin/granular" theory temperature --phi 0.4 --e 0.93 --model lsjc --json > "$d/cli.json"
/usr/bin/python3 - "$d/out.txt" "$d/cli.json" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().split("\n")
name, value = lines[0].split()
assert name == "T*_LSJC", lines
cli = json.load(open(sys.argv[2]))["rows"][0]["T*_LSJC"]
assert float(value) == cli, (value, cli)  # the same library code: bit for bit
assert lines[1] == "time unit 0.5 s", lines
PY
# The installed Python module gives the same T*.
if [ -d "$d/prefix/lib/python3/dist-packages" ]; then
  PYTHONPATH="$d/prefix/lib/python3/dist-packages" /usr/bin/python3 - "$d/cli.json" <<'PY'
import json, sys
import granular
t = granular.theory.temperature(0.4, 0.93, model="lsjc")["T*_LSJC"]
assert float(t) == json.load(open(sys.argv[1]))["rows"][0]["T*_LSJC"], t
assert "dist-packages" in granular.__file__, granular.__file__  # the installed one
PY
fi
# Relocated data: the installed program reads share/granular, not the source tree (one case
# removed from the installed copy disappears from its list).
cases=$("$d/prefix/bin/granular" validate --list | wc -l)
rm "$d/prefix/share/granular/data/validation/q_const093_phi200_T.toml"
fewer=$("$d/prefix/bin/granular" validate --list | wc -l)
[ "$fewer" -eq $((cases - 1)) ] ||
  { echo "installed granular lists $fewer cases after one of $cases was removed"; exit 1; }
echo "downstream project: OK"
