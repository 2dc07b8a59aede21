"""Runs that start from states written by other codes (scene key initial.from): a LAMMPS data file
made by LAMMPS's own write_data (tests/io/data/state_tilted.data, from in.make_state: SI units,
atom style sphere, a triclinic cell leaning by xz = 0.3 Lx), an extended XYZ file written by ASE,
and the toolkit's own export read back.

Run by ctest (tests/io/CMakeLists.txt) as
    /usr/bin/python3 -m pytest tests/io/test_particle_import.py --granular BUILD/granular
Each run lasts 2e-6 strain after the hand-over (the shortest the scene checks allow), so its
final frame is the start state moved by |v| t, below 1e-5 sigma at these speeds (the closest pair
is 0.38 sigma apart: no collision in between): positions agree to 1e-4 sigma, velocities and spins
exactly up to the unit conversion's rounding, and the Lees-Edwards offset is the file's tilt plus
the 2e-6 Lz of shear.
"""
import math
import os
import subprocess

import h5py
import numpy as np
import pytest

ase = pytest.importorskip("ase")
ase_io = pytest.importorskip("ase.io")

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(SRC, "tests", "io", "data")
SIGMA = 0.0048          # m (default scene)
T_UNIT = 0.5            # s: 1 / gamma_dot of the default scene
N, PHI = 125, 0.2
L = (N * math.pi / 6.0 / PHI) ** (1.0 / 3.0)  # box edge in sigma


def run(granular, out, source, *sets, check=True):
    args = [granular, "run", os.path.join(SRC, "data", "scenes", "default.toml"), "--out", str(out),
            "--quiet", "--set", f"particles.count={N}", "--set", f"particles.solid_fraction={PHI}",
            "--set", "run.equilibration_strain=0", "--set", "run.duration_strain=2e-6",
            "--set", "output.sample_interval_strain=1e-6", "--set", "output.snapshot_interval_strain=0",
            "--set", "output.checkpoint_interval_strain=0",
            "--set", f'initial.from="{source}"']
    for s in sets:
        args += ["--set", s]
    return subprocess.run(args, check=check, capture_output=True, text=True)


def final_frame(out):
    with h5py.File(os.path.join(str(out), "trajectory.h5"), "r") as f:
        p = f["particles/all"]
        return dict(x=p["position/value"][-1], v=p["velocity/value"][-1],
                    w=p["spin/value"][-1] if "spin" in p else None,
                    species=p["species/value"][-1],
                    offset=float(np.ravel(p["box/lees_edwards_offset/value"][-1])[0]))


def centred(x, lo, tilt):
    """File positions (sigma) in the toolkit's box [-L/2, L/2)^3 with the images across z
    shifted by the tilt."""
    r = x - lo - 0.5 * L
    k = np.floor((r[:, 2] + 0.5 * L) / L)
    r[:, 2] -= k * L
    r[:, 0] -= k * (tilt % L)
    return r - L * np.floor(r / L + 0.5)


def assert_same_positions(got, want):
    d = got - want
    d -= L * np.round(d / L)
    assert np.abs(d).max() < 1e-4, np.abs(d).max()


def read_lammps_data(path):
    """The Atoms (sphere) and Velocities sections by id, read independently of the toolkit."""
    lines = open(path).read().split("\n")
    atoms, vel = {}, {}
    section = None
    for line in lines:
        t = line.split("#")[0].split()
        if not t:
            continue
        if t[0] in ("Atoms", "Velocities", "Masses"):
            section = t[0]
        elif section == "Atoms":
            atoms[int(t[0])] = [float(v) for v in t[1:7]]
        elif section == "Velocities":
            vel[int(t[0])] = [float(v) for v in t[1:7]]
        elif line.strip().endswith("xy xz yz"):
            tilt = float(t[1])
    ids = sorted(atoms)
    a = np.array([atoms[i] for i in ids])
    v = np.array([vel[i] for i in ids])
    return a[:, 3:6], v[:, 0:3], v[:, 3:6], a[:, 1], a[:, 0], tilt


def test_lammps_write_data_state(granular, tmp_path):
    x, v, w, diameter, types, tilt = read_lammps_data(os.path.join(DATA, "state_tilted.data"))
    assert len(x) == N and np.all(diameter == SIGMA) and np.all(types == 1)
    run(granular, tmp_path / "r", os.path.join(DATA, "state_tilted.data"), 'initial.from_units="si"',
        'collision.tangential="rough"', "collision.mu=0.3", "collision.beta0=0.2")
    f = final_frame(tmp_path / "r")
    assert f["offset"] == pytest.approx(tilt / SIGMA + 2e-6 * L, rel=1e-9)
    assert_same_positions(f["x"], centred(x / SIGMA, 0.0, tilt / SIGMA))
    np.testing.assert_allclose(f["v"], v * T_UNIT / SIGMA, rtol=1e-13)
    np.testing.assert_allclose(f["w"], w * T_UNIT, rtol=1e-13)
    assert np.all(f["species"] == 0)  # LAMMPS type 1


def lattice_atoms(tilt):
    """125 particles on a simple cubic lattice of the box, with velocities, spins and types as
    ASE arrays; the cell leans by `tilt` (sigma)."""
    g = (np.arange(5) + 0.5) * L / 5
    pos = np.array([[a, b, c] for c in g for b in g for a in g])
    rng = np.random.default_rng(7)
    atoms = ase.Atoms(symbols=["X"] * N, positions=pos, cell=[[L, 0, 0], [0, L, 0], [tilt, 0, L]],
                      pbc=True)
    atoms.new_array("velo", rng.normal(size=(N, 3)))
    atoms.new_array("omega", rng.normal(size=(N, 3)))
    atoms.new_array("type", (pos[:, 2] < 0.5 * L).astype(int))
    return atoms


def test_ase_extxyz_state(granular, tmp_path):
    tilt = -0.2 * L
    atoms = lattice_atoms(tilt)
    path = str(tmp_path / "ase.xyz")
    ase_io.write(path, atoms, format="extxyz")
    run(granular, tmp_path / "r", path, 'collision.tangential="rough"', "collision.mu=0.3",
        "collision.beta0=0.2")
    f = final_frame(tmp_path / "r")
    back = ase_io.read(path)  # what ASE wrote (it rounds to 8 decimals)
    assert f["offset"] == pytest.approx(tilt % L + 2e-6 * L, rel=1e-9)
    assert_same_positions(f["x"], centred(back.positions, 0.0, tilt))
    np.testing.assert_allclose(f["v"], back.arrays["velo"], rtol=1e-14)
    np.testing.assert_allclose(f["w"], back.arrays["omega"], rtol=1e-14)
    np.testing.assert_array_equal(f["species"], back.arrays["type"])


def test_own_export_continues(granular, tmp_path):
    """A sheared run's export (a tilted cell, stated units) is the start of the next run."""
    a = tmp_path / "a"
    subprocess.run([granular, "run", os.path.join(SRC, "data", "scenes", "default.toml"), "--out", str(a),
                    "--quiet", "--set", f"particles.count={N}", "--set", f"particles.solid_fraction={PHI}",
                    "--set", "run.equilibration_strain=0", "--set", "run.duration_strain=0.7"],
                   check=True, capture_output=True)
    xyz = str(tmp_path / "a.xyz")
    subprocess.run([granular, "analyze", str(a / "trajectory.h5"), "export", "--format", "extxyz",
                    "--output", xyz], check=True, capture_output=True)
    with h5py.File(str(a / "trajectory.h5"), "r") as h:
        p = h["particles/all"]
        want_x, want_v = p["position/value"][-1], p["velocity/value"][-1]
        want_offset = float(np.ravel(p["box/lees_edwards_offset/value"][-1])[0])
    assert 0.1 < want_offset < L - 0.1  # a leaning cell
    run(granular, tmp_path / "b", xyz)
    f = final_frame(tmp_path / "b")
    assert f["offset"] == pytest.approx(want_offset + 2e-6 * L, rel=1e-9)
    assert_same_positions(f["x"], want_x)
    np.testing.assert_allclose(f["v"], want_v, rtol=1e-12)


@pytest.mark.parametrize("change, message", [
    (lambda a: a.positions.__setitem__(3, a.positions[2] + [0.5, 0, 0]), "overlap"),
    (lambda a: a.set_cell(a.cell * 1.01, scale_atoms=True), "particles.solid_fraction"),
])
def test_refused_states_name_the_problem(granular, tmp_path, change, message):
    atoms = lattice_atoms(0.0)
    change(atoms)
    path = str(tmp_path / "bad.xyz")
    ase_io.write(path, atoms, format="extxyz")
    r = run(granular, tmp_path / "r", path, check=False)
    assert r.returncode != 0
    assert "initial.from" in r.stderr and message in r.stderr, r.stderr


def test_wrong_count_and_sizes(granular, tmp_path):
    path = str(tmp_path / "few.xyz")
    ase_io.write(path, lattice_atoms(0.0)[:100], format="extxyz")
    r = run(granular, tmp_path / "r", path, check=False)
    assert r.returncode != 0 and "holds 100 particles, the scene 125" in r.stderr, r.stderr
    atoms = lattice_atoms(0.0)
    atoms.new_array("radius", np.full(N, 0.6))
    path = str(tmp_path / "big.xyz")
    ase_io.write(path, atoms, format="extxyz")
    r = run(granular, tmp_path / "r2", path, check=False)
    assert r.returncode != 0 and "has diameter 1.2 sigma" in r.stderr, r.stderr
