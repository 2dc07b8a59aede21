"""Frames exported for viewers (`granular analyze FILE.h5 export`), read back with ASE, and
the H5MD trajectory itself read with MDAnalysis.

Run by ctest (tests/io/CMakeLists.txt) as
    /usr/bin/python3 -m pytest tests/io/test_frame_export.py --granular BUILD/granular
Short runs of the shipped default scene (Lees-Edwards, rough grains, a snapshot at a strain
that is not a whole number so that the cell is tilted) and of a bounded scene; every frame of
the H5MD file (read with h5py) is compared with the extended XYZ and the LAMMPS dump as ASE
reads them: positions wrapped and unwrapped, velocities, spins, species, the cell with its
Lees-Edwards tilt, and the periodicity. The text carries the shortest round-trip form of each
double, so the values agree exactly.
"""
import os
import subprocess

import h5py
import numpy as np
import pytest

ase_io = pytest.importorskip("ase.io")

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run(granular, out, scene, *sets):
    args = [granular, "run", os.path.join(SRC, "data", "scenes", scene), "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True, text=True)
    return os.path.join(str(out), "trajectory.h5")


def h5_frames(path):
    """Per frame: time, wrapped and unwrapped positions, velocities, spins, species, box."""
    with h5py.File(path, "r") as f:
        group = f["parameters"].attrs["particle_group"]
        group = group.decode() if isinstance(group, bytes) else group
        p = f["particles"][group]
        x = p["position/value"][()]
        img = p["image/value"][()]
        cell = p["box/edges/value"][()]  # per frame: the edge vectors as rows
        edges = np.array([np.diag(c) for c in cell])
        offset = p["box/lees_edwards_offset/value"][()]
        shift = p["le_shift_x/value"][()] if "le_shift_x" in p else np.zeros(x.shape[:2])
        spin = p["spin/value"][()] if "spin" in p else None
        frames = []
        for k in range(x.shape[0]):
            unwrapped = x[k] + img[k] * edges[k]  # LE: the shift across z is in le_shift_x
            unwrapped[:, 0] += shift[k]
            frames.append(dict(t=p["position/time"][k], x=x[k], xu=unwrapped,
                               v=p["velocity/value"][k], w=None if spin is None else spin[k],
                               species=p["species/value"][k], edges=edges[k], cell=cell[k],
                               offset=float(np.ravel(offset[k])[0])))
        return frames


def export(granular, h5, out, fmt, unwrapped=False):
    args = [granular, "analyze", h5, "export", "--format", fmt, "--output", out]
    if unwrapped:
        args.append("--unwrapped")
    subprocess.run(args, check=True, capture_output=True, text=True)


def folded_tilt(offset, lx):
    t = np.fmod(offset, lx)
    if t >= 0.5 * lx:
        t -= lx
    if t < -0.5 * lx:
        t += lx
    return t


@pytest.fixture(scope="module")
def sheared(granular, tmp_path_factory):
    out = tmp_path_factory.mktemp("sheared")
    h5 = run(granular, out / "run", "default.toml", "particles.count=300",
             "collision.tangential=\"rough\"", "collision.mu=0.3", "collision.beta0=0.2",
             "initial.melt_collisions_per_particle=2", "run.equilibration_strain=0",
             "run.duration_strain=1.3", "output.sample_interval_strain=0.25",
             "output.snapshot_interval_strain=0.25")
    return out, h5


def test_extxyz_matches_the_h5md_frames(granular, sheared):
    out, h5 = sheared
    frames = h5_frames(h5)
    assert len(frames) >= 5
    assert any(abs(folded_tilt(f["offset"], f["edges"][0])) > 1e-3 for f in frames)  # a tilted cell
    for unwrapped in (False, True):
        path = str(out / ("u.xyz" if unwrapped else "w.xyz"))
        export(granular, h5, path, "extxyz", unwrapped)
        atoms = ase_io.read(path, index=":")
        assert len(atoms) == len(frames)
        for a, f in zip(atoms, frames):
            lx, ly, lz = f["edges"]
            expect_cell = [[lx, 0, 0], [0, ly, 0], [folded_tilt(f["offset"], lx), 0, lz]]
            np.testing.assert_array_equal(a.cell[:], expect_cell)
            assert list(a.pbc) == [True, True, True]
            assert a.info["Time"] == pytest.approx(f["t"], rel=0, abs=0)
            np.testing.assert_array_equal(a.positions, f["xu"] if unwrapped else f["x"])
            np.testing.assert_array_equal(a.arrays["velo"], f["v"])
            np.testing.assert_array_equal(a.arrays["omega"], f["w"])
            np.testing.assert_array_equal(a.arrays["type"], f["species"])


def test_h5md_reads_in_mdanalysis(granular, sheared):
    """The trajectory itself opens in MDAnalysis (reduced units: convert_units=False): positions,
    velocities, time and the triclinic box of every frame as written, to MDAnalysis's float32."""
    from MDAnalysis.coordinates import H5MD as h5md  # python3-mdanalysis (.ci/deps)
    _, h5 = sheared
    frames = h5_frames(h5)
    reader = h5md.H5MDReader(h5, convert_units=False)
    assert reader.n_frames == len(frames)
    eps = 2.0 ** -23  # float32 rounding
    for ts, f in zip(reader, frames):
        scale = np.abs(f["x"]).max()
        np.testing.assert_allclose(ts.positions, f["x"], rtol=eps, atol=eps * scale)
        np.testing.assert_allclose(ts.velocities, f["v"], rtol=eps, atol=eps * np.abs(f["v"]).max())
        assert ts.time == pytest.approx(f["t"], rel=eps)
        lx, ly, lz = f["edges"]
        tilt = folded_tilt(f["offset"], lx)
        np.testing.assert_array_equal(f["cell"], [[lx, 0, 0], [0, ly, 0], [tilt, 0, lz]])
        c = np.hypot(tilt, lz)
        expect = [lx, ly, c, 90.0, np.degrees(np.arccos(tilt / c)), 90.0]
        np.testing.assert_allclose(ts.dimensions, expect, rtol=1e-6)


def test_lammps_dump_matches_the_h5md_frames(granular, sheared):
    out, h5 = sheared
    frames = h5_frames(h5)
    path = str(out / "w.dump")
    export(granular, h5, path, "lammps-dump")
    atoms = ase_io.read(path, index=":", format="lammps-dump-text")
    assert len(atoms) == len(frames)
    for a, f in zip(atoms, frames):
        lx, ly, lz = f["edges"]
        tilt = folded_tilt(f["offset"], lx)
        # ASE rebuilds the cell from LAMMPS's bounds and tilt (rounding only).
        np.testing.assert_allclose(a.cell[:], [[lx, 0, 0], [0, ly, 0], [tilt, 0, lz]], atol=1e-12)
        # The positions as written; ASE recovers the box's lower corner (xlo from LAMMPS's
        # xlo_bound and the tilt) as the cell displacement.
        np.testing.assert_array_equal(a.positions, f["x"])
        np.testing.assert_allclose(a.get_celldisp().ravel(), [-0.5 * lx, -0.5 * ly, -0.5 * lz],
                                   rtol=0, atol=1e-12)
        np.testing.assert_array_equal(a.get_atomic_numbers(), f["species"] + 1)


def test_bounded_box_is_not_periodic_in_z(granular, tmp_path):
    h5 = run(granular, tmp_path / "run", "bounded_cross_engine.toml", "particles.count=200",
             "run.equilibration_strain=0", "run.duration_strain=0.5",
             "output.snapshot_interval_strain=0.25")
    frames = h5_frames(h5)
    path = str(tmp_path / "b.xyz")
    export(granular, h5, path, "extxyz")
    atoms = ase_io.read(path, index=":")
    for a, f in zip(atoms, frames):
        assert list(a.pbc) == [True, True, False]
        assert a.cell[2][0] == 0.0
        np.testing.assert_array_equal(a.positions, f["x"])
    dump = str(tmp_path / "b.dump")
    export(granular, h5, dump, "lammps-dump")
    with open(dump) as fh:
        assert "ITEM: BOX BOUNDS pp pp ff\n" in fh.read()


def test_existing_output_is_refused(granular, sheared):
    out, h5 = sheared
    path = str(out / "twice.xyz")
    export(granular, h5, path, "extxyz")
    r = subprocess.run([granular, "analyze", h5, "export", "--output", path], capture_output=True,
                       text=True)
    assert r.returncode != 0 and "exists" in r.stderr
    r = subprocess.run([granular, "analyze", h5, "export", "--format", "pdb", "--output",
                        str(out / "x.pdb")], capture_output=True, text=True)
    assert r.returncode != 0 and "extxyz, lammps-dump" in r.stderr
