"""Shared by the sweep tests: the command line of a small sweep, and the comparison of two
sweep directories run by run."""
import glob
import json
import os

import h5py
import numpy as np

SCENE = os.path.join(os.path.dirname(__file__), "..", "..", "data", "scenes", "default.toml")
# Fields that differ between equal runs: timings, the code version, how many segments it took.
NOT_PHYSICS = ("wall_time", "per_second", "code_version", "segment")


def sweep_args(granular, out, count=300, strain=2, seeds="1,2"):
    return [granular, "sweep", SCENE, "--set", f"particles.count={count}",
            "--set", "run.equilibration_strain=1", "--set", f"run.duration_strain={strain}",
            "--set", f"output.snapshot_interval_strain={strain / 4}",
            "--vary", "particles.solid_fraction=0.2,0.3", "--vary", f"seed={seeds}",
            "--out", str(out), "--progress", "1000"]


def physics(summary):
    return {k: v for k, v in summary.items() if not any(t in k for t in NOT_PHYSICS)}


def frames(run_dir):
    """{time: (positions, velocities)} over trajectory.h5 and the parts of resumed segments."""
    out = {}
    for f in sorted(glob.glob(f"{run_dir}/trajectory*.h5")):
        with h5py.File(f) as h:
            t = h["particles/all/position/time"][...]
            p = h["particles/all/position/value"][...]
            v = h["particles/all/velocity/value"][...]
            for k, tk in enumerate(t):
                out[float(tk)] = (p[k], v[k])
    return out


def assert_same_runs(reference, other):
    """Every run of sweep directory `other` equals the run of `reference` (uninterrupted): the
    summary field for field but timings, and every frame of the reference bit for bit (a resumed
    run also holds the frame where it was stopped)."""
    names = sorted(os.path.basename(p) for p in glob.glob(f"{reference}/runs/*") if os.path.isdir(p))
    assert names == sorted(os.path.basename(p) for p in glob.glob(f"{other}/runs/*") if os.path.isdir(p))
    assert names
    for n in names:
        with open(f"{reference}/runs/{n}/summary.json") as fa, open(f"{other}/runs/{n}/summary.json") as fb:
            assert physics(json.load(fa)) == physics(json.load(fb)), n
        fa, fb = frames(f"{reference}/runs/{n}"), frames(f"{other}/runs/{n}")
        assert len(fa) > 1 and set(fa) <= set(fb), (n, sorted(fa), sorted(fb))
        for t in fa:
            assert np.array_equal(fa[t][0], fb[t][0]) and np.array_equal(fa[t][1], fb[t][1]), (n, t)


def csv_physics(path):
    with open(path) as f:
        rows = [line.rstrip("\n").split(",") for line in f if not line.startswith("#")]
    keep = [i for i, h in enumerate(rows[0]) if not any(t in h for t in NOT_PHYSICS)]
    return [[r[i] for i in keep] for r in rows]
