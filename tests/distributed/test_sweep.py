"""granular sweep on one process (no MPI needed): a sweep stopped by SIGTERM (as Slurm's time
limit stops it) continues each stopped run from its checkpoint on the next invocation and ends
with the runs of an uninterrupted sweep, bit for bit; the tables name the code and the scene; a
directory holding another sweep is refused; bad values name the point before anything runs."""
import os
import signal
import subprocess
import time

from sweep_helpers import assert_same_runs, csv_physics, sweep_args

LONG = dict(count=3000, strain=30, seeds="1,2")


def test_stopped_sweep_continues_from_checkpoints(granular, tmp_path):
    ref, out = tmp_path / "ref", tmp_path / "stopped"
    subprocess.run(sweep_args(granular, ref, **LONG), check=True, capture_output=True)
    p = subprocess.Popen(sweep_args(granular, out, **LONG), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()  # stop it while the first run is under way
    while not list((out / "runs").glob("*.claim")) and time.time() - t0 < 60:
        time.sleep(0.02)
    time.sleep(0.3)
    p.send_signal(signal.SIGTERM)
    stdout, stderr = p.communicate(timeout=120)
    assert p.returncode == 130, stderr
    assert "interrupted" in stdout
    stopped = [n for n in os.listdir(out / "runs") if (out / "runs" / n / "checkpoint.h5").exists()
               and not (out / "runs" / f"{n}.json").exists()]
    assert stopped, os.listdir(out / "runs")
    r = subprocess.run(sweep_args(granular, out, **LONG), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for n in stopped:
        assert f"{n}: continuing from its checkpoint" in r.stderr, r.stderr
    assert "never finished" not in r.stderr  # a stop is not a kill: no claim was left
    assert_same_runs(ref, out)
    assert csv_physics(ref / "sweep.csv") == csv_physics(out / "sweep.csv")


def test_tables_refusals_and_errors(granular, tmp_path):
    out = tmp_path / "s"
    r = subprocess.run(sweep_args(granular, out), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out / "sweep.csv") as f:
        head = f.readline()
    assert head.startswith("# granular sweep, code ") and "default.toml" in head
    assert "--set particles.count=300" in head
    # Another plan into the same directory: refused, nothing changed.
    before = (out / "sweep.csv").read_bytes()
    r = subprocess.run(sweep_args(granular, out, seeds="1,3"), capture_output=True, text=True)
    assert r.returncode != 0 and "holds a sweep of other points" in r.stderr, r.stderr
    assert (out / "sweep.csv").read_bytes() == before
    # A bad value names its point and key before anything runs.
    bad = tmp_path / "bad"
    args = sweep_args(granular, bad)
    args[args.index("particles.solid_fraction=0.2,0.3")] = "particles.solid_fraction=0.2,0.95"
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode != 0
    assert "sweep point 002_solid_fraction=0.95_seed=1" in r.stderr and "particles.solid_fraction" in r.stderr
    assert not bad.exists()
    # --list prints the points without running them.
    r = subprocess.run(sweep_args(granular, tmp_path / "l") + ["--list"], capture_output=True, text=True)
    assert r.stdout.split("\n")[0].split() == ["000_solid_fraction=0.2_seed=1",
                                               "particles.solid_fraction=0.2", "seed=1"]
    assert not (tmp_path / "l").exists()
