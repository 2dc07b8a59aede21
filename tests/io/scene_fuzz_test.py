#!/usr/bin/python3
"""Tier: fuzz. Seeded one-value mutations of the shipped scenes, each run by `granular run`.

Every key of data/scenes/*.toml is a candidate; one value at a time is replaced by a hostile
one (inf, nan, 0, -1, 1e300, 1e-300, integers that do not fit 32 or 64 bits, a string for a
number, an empty array, a wrong or missing unit). The run is shrunk (few particles, a tiny
duration) through --set overrides, except for the mutated key itself. Each run must
  - not crash (no signal) and not hang (per-run timeout), and
  - exit 0, or exit non-zero with an error message that names the mutated key.
No --out is given, so nothing is written.

usage: scene_fuzz_test.py <granular binary> <source dir> [mutations] [seed]
"""
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

NUMBERS = ["inf", "-inf", "nan", "0", "-1", "1e300", "-1e300", "1e-300", "4294967298",
           "9223372036854775807", '"abc"', "[]"]
# Dimensional values keep their unit (or lose it, or get a wrong one).
QUANTITIES = ['"inf {u}"', '"-inf {u}"', '"nan {u}"', '"0 {u}"', '"-1 {u}"', '"1e300 {u}"',
              '"1e-300 {u}"', '"1e400 {u}"', '"4294967298 {u}"', '"1 parsec"', "1", "[]"]
# Shrinks every run; an override of the mutated key is left out (it would hide the mutation).
SHRINK = {
    "edmd": {"particles.count": "108", "run.duration_strain": "0.2",
             "run.equilibration_strain": "0", "output.sample_interval_strain": "0",
             "initial.melt_collisions_per_particle": "2"},
    # Bounded scenes: 3000 grains in a gap of 25 sigma give a box wider than 4 sigma, and leave
    # the FCC-melt start room for the shipped phi <= 0.59.
    "walls": {"particles.count": "3000", "boundary.sigma_star": "0.04",
              "run.duration_strain": "0.2", "run.equilibration_strain": "0",
              "output.sample_interval_strain": "0", "output.wall_stress_interval_strain": "0",
              "initial.melt_collisions_per_particle": "2"},
    "dem": {"particles.count": "108", "run.duration_strain": "0.002",
            "run.equilibration_strain": "0", "output.sample_interval_strain": "0",
            "dem.threads": "1"},
    # DEM between walls: the scene's gap, 300 grains at phi = 0.45 (a small box of a dense bed
    # need not pack), a fresh amorphous start (a hand-over's source file does not exist here).
    "dem_walls": {"particles.count": "300", "run.duration_strain": "0.002",
                  "run.equilibration_strain": "0", "output.sample_interval_strain": "0",
                  "output.wall_stress_interval_strain": "0", "dem.threads": "1",
                  "initial.from": '""', "initial.placement": '"random_dense"',
                  "particles.solid_fraction": "0.45"},
}
# A hang is no exit within this time. The slowest honest mutation (a TC window of 1e-300 us
# on the Fig. 20 bed: inelastic collapse, many rapid collisions) takes 15 s on an idle core,
# and the suite runs beside other tests on 2 cores.
TIMEOUT_S = 60.0


def scene_entries(path):
    """(line index, dotted key, value text) of every `key = value` line of a simple scene."""
    section, entries = "", []
    with open(path) as f:
        lines = f.read().split("\n")
    for i, line in enumerate(lines):
        stripped = line.split("#", 1)[0].strip() if '"' not in line else line.strip()
        m = re.match(r"^\[([A-Za-z_.]+)\]$", stripped)
        if m:
            section = m.group(1)
            continue
        m = re.match(r'^([A-Za-z_0-9]+)\s*=\s*("[^"]*"|\[[^\]]*\]|[^#\s]+)', line)
        if m:
            key = (section + "." if section else "") + m.group(1)
            entries.append((i, key, m.group(2)))
    return lines, entries


def mutations_for(value):
    m = re.match(r'^"([-+0-9.eE]+)\s+(\S+)"$', value)
    if m:
        unit = m.group(2)
        return [q.format(u=unit) for q in QUANTITIES]
    return NUMBERS


def main():
    binary, source = os.path.abspath(sys.argv[1]), sys.argv[2]
    count = int(sys.argv[3]) if len(sys.argv) > 3 else 300
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 20020
    scene_dir = os.path.join(source, "data", "scenes")
    candidates = []
    for name in sorted(os.listdir(scene_dir)):
        if not name.endswith(".toml"):
            continue
        path = os.path.join(scene_dir, name)
        lines, entries = scene_entries(path)
        engine = "dem" if any(k == "engine" and v == '"dem"' for _, k, v in entries) else "edmd"
        if any(k == "boundary.type" and v == '"walls"' for _, k, v in entries):
            engine = "dem_walls" if engine == "dem" else "walls"
        for index, key, value in entries:
            for new in mutations_for(value):
                candidates.append((name, engine, lines, index, key, value, new))
    rng = random.Random(seed)
    chosen = rng.sample(candidates, min(count, len(candidates)))

    workdir = tempfile.mkdtemp(prefix="granular_scene_fuzz_")

    def run_one(job):
        number, (name, engine, lines, index, key, value, new) = job
        mutated = list(lines)
        mutated[index] = mutated[index].replace(value, new, 1)
        path = os.path.join(workdir, "m%04d_%s" % (number, name))
        with open(path, "w") as f:
            f.write("\n".join(mutated))
        args = [binary, "run", path, "--quiet"]
        shrink = dict(SHRINK[engine])
        gap = [v for _, k, v in scene_entries(os.path.join(scene_dir, name))[1] if k == "boundary.gap"]
        if engine == "walls" and gap:
            # A scene that gives the gap directly: the same 25 sigma, in the diameter's unit, and
            # fewer grains (the shipped one of these is the dense bed under gravity of Fig. 20).
            d = [v for _, k, v in scene_entries(os.path.join(scene_dir, name))[1]
                 if k == "particles.diameter"][0]
            number, unit = d.strip('"').split()
            del shrink["boundary.sigma_star"]
            shrink["boundary.gap"] = '"%g %s"' % (25.0 * float(number), unit)
            shrink["particles.count"] = "1500"
        for k, v in shrink.items():
            if k != key:
                args += ["--set", "%s=%s" % (k, v)]
        label = "%s: %s = %s (was %s)" % (name, key, new, value)
        start = time.monotonic()
        try:
            p = subprocess.run(args, capture_output=True, text=True, timeout=TIMEOUT_S,
                               cwd=workdir)
        except subprocess.TimeoutExpired:
            return label, "hang (no exit within %.0f s)" % TIMEOUT_S, time.monotonic() - start
        elapsed = time.monotonic() - start
        if p.returncode < 0:
            return label, "killed by signal %d: %s" % (-p.returncode, p.stderr[-400:]), elapsed
        if p.returncode == 0:
            return label, None, elapsed
        if key not in p.stderr:
            return label, "exit %d, message does not name %s: %s" % (
                p.returncode, key, p.stderr.strip()[-400:]), elapsed
        return label, None, elapsed

    start = time.monotonic()
    failures, slowest = [], (0.0, "")
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for label, problem, elapsed in pool.map(run_one, enumerate(chosen)):
            slowest = max(slowest, (elapsed, label))
            if problem:
                failures.append("%s\n    %s" % (label, problem))
    shutil.rmtree(workdir, ignore_errors=True)
    print("%d mutations of %d candidates (seed %d) in %.1f s; slowest run %.1f s (%s)" % (
        len(chosen), len(candidates), seed, time.monotonic() - start, slowest[0], slowest[1]))
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
