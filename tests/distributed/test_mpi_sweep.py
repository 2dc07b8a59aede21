"""granular sweep and granular validate over MPI ranks (issue 15) against the one-process run.

Real ranks of Debian's OpenMPI (mpirun --oversubscribe: 2-3 ranks on the CI's 2 cores):
- a sweep on 2 ranks gives, point for point, the same runs as one process: summary.json equal
  field for field (all but timings), positions and velocities of every trajectory frame equal
  bit for bit, the same sweep.csv physics columns;
- a rank killed with SIGKILL in the middle of its run, under `mpirun --enable-recovery`: rank 0
  reports the silent rank, gives the run to another rank, and that run equals the one-process run;
- the same kill under plain mpirun ends the job (the other ranks stop on SIGTERM and leave
  checkpoints); the next invocation reports the killed run (host, rank, pid), continues the
  stopped ones from their checkpoints and runs only the points without a result;
- `granular validate` on 2 ranks writes the same run records as one process.
"""
import glob
import json
import os
import shutil
import signal
import subprocess
import time

import pytest
from sweep_helpers import assert_same_runs, csv_physics, sweep_args

MPIRUN = shutil.which("mpirun")
pytestmark = pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           # containers without ptrace: OpenMPI's shared-memory single copy (CMA) fails there
           OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_rmaps_base_oversubscribe="1")


def mpi(np_, args, recovery=False):
    cmd = [MPIRUN, "--oversubscribe", "-np", str(np_)]
    if recovery:
        cmd.append("--enable-recovery")
    return cmd + args


def test_sweep_on_two_ranks_equals_one_process(granular, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    subprocess.run(sweep_args(granular, one), check=True, env=ENV, capture_output=True)
    r = subprocess.run(mpi(2, sweep_args(granular, two)), env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "on each of 2 ranks" in r.stderr
    assert "on rank 1" in r.stderr  # rank 1 did run points
    assert_same_runs(one, two)
    assert csv_physics(one / "sweep.csv") == csv_physics(two / "sweep.csv")
    # Rank 0 gathered every record; a rerun has nothing to do.
    r = subprocess.run(mpi(2, sweep_args(granular, two)), env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "4 points: 4 cached, 0 run" in r.stdout


def wait_for_claim(out, rank, timeout=60):
    """The pid of the process of `rank` once it has started a run (its claim file)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        for f in glob.glob(f"{out}/runs/*.claim"):
            try:
                with open(f) as fh:
                    c = json.load(fh)
            except (OSError, ValueError):
                continue
            if c["rank"] == rank:
                return c["pid"], os.path.basename(f)[:-len(".claim")]
        time.sleep(0.05)
    raise AssertionError(f"rank {rank} started no run within {timeout} s")


# Runs of about 2-4 s each, so that a kill lands in the middle of one.
LONG = dict(count=3000, strain=30, seeds="1,2")


def test_killed_rank_is_reported_and_its_run_redone_by_another(granular, tmp_path):
    one, out = tmp_path / "one", tmp_path / "mpi"
    subprocess.run(sweep_args(granular, one, **LONG), check=True, env=ENV, capture_output=True)
    p = subprocess.Popen(mpi(3, sweep_args(granular, out, **LONG) + ["--rank-timeout", "5"], recovery=True),
                         env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pid, point = wait_for_claim(out, 1)
    os.kill(pid, signal.SIGKILL)
    stdout, stderr = p.communicate(timeout=300)
    assert "rank 1 has been silent" in stderr, stderr
    assert point in stderr
    assert "4 points: 0 cached, 4 run, 0 failed" in stdout, stdout + stderr
    assert_same_runs(one, out)
    with open(out / "runs" / f"{point}.json") as f:
        assert json.load(f)["attempts"] == 2


def test_killed_job_is_finished_by_the_next_invocation(granular, tmp_path):
    one, out = tmp_path / "one", tmp_path / "mpi"
    subprocess.run(sweep_args(granular, one, **LONG), check=True, env=ENV, capture_output=True)
    p = subprocess.Popen(mpi(3, sweep_args(granular, out, **LONG)), env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pid, point = wait_for_claim(out, 1)
    os.kill(pid, signal.SIGKILL)
    _, stderr = p.communicate(timeout=300)
    assert p.returncode != 0  # plain mpirun ends the whole job
    done_before = {os.path.basename(f) for f in glob.glob(f"{out}/runs/*.json")}
    assert f"{point}.json" not in done_before
    r = subprocess.run(mpi(2, sweep_args(granular, out, **LONG)), env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"run {point} [{point}] was started on" in r.stderr, r.stderr
    assert f"by rank 1 of 3 (pid {pid})" in r.stderr
    assert f"4 points: {len(done_before)} cached, {4 - len(done_before)} run, 0 failed" in r.stdout
    assert_same_runs(one, out)


def test_validate_on_two_ranks_writes_the_one_process_records(granular, tmp_path):
    args = ["validate", "--quick", "--only", "q_smooth084_phi200_T", "q_const093_phi200_T",
            "--no-figures", "--progress", "1000"]
    one = subprocess.run([granular] + args + ["--out", str(tmp_path / "one")], env=ENV,
                         capture_output=True, text=True)
    two = subprocess.run(mpi(2, [granular] + args + ["--out", str(tmp_path / "two")]), env=ENV,
                         capture_output=True, text=True)
    assert one.returncode == two.returncode, two.stderr
    assert "on each of 2 ranks" in two.stderr

    def strip(j):
        if isinstance(j, dict):
            return {k: strip(v) for k, v in j.items()
                    if k != "rank" and not any(t in k for t in ("wall", "per_second"))}
        if isinstance(j, list):
            return [strip(x) for x in j]
        return j

    runs = sorted(os.path.basename(f) for f in glob.glob(f"{tmp_path}/one/runs/*.json"))
    assert len(runs) == 2
    for f in runs:
        with open(tmp_path / "one" / "runs" / f) as a, open(tmp_path / "two" / "runs" / f) as b:
            assert strip(json.load(a)) == strip(json.load(b)), f
    table = [line for line in two.stdout.splitlines() if line.startswith("q_")]
    assert table == [line for line in one.stdout.splitlines() if line.startswith("q_")]
