"""The Python module `granular` against the CLI, exactly.

Run by ctest (tests/python/CMakeLists.txt) as
    /usr/bin/python3 -m pytest tests/python/test_module.py --granular BUILD/granular
with PYTHONPATH=BUILD/python. Each entry point is compared with the JSON the `granular` program
prints for the same input: the theory quantities value for value (the same C++ code, so equal
to the last bit), scene errors message for message, and a short run's summary field for field
(the same seed gives the same trajectory bit for bit on the same build).
"""
import json
import os
import subprocess

import numpy as np
import pytest

import granular

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT = os.path.join(SRC, "data", "scenes", "default.toml")


def cli(program, *args):
    r = subprocess.run([program, *args], capture_output=True, text=True)
    return r


def cli_json(program, *args):
    r = cli(program, *args)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


CASES = [
    ("temperature", {}, []),
    ("temperature", {"model": "gaussian", "g0": "torquato"}, ["--model", "gaussian", "--g0", "torquato"]),
    ("stresses", {}, []),
    ("stresses", {"model": "lsjc", "g0": "seed", "phi_max": 0.66}, ["--model", "lsjc", "--g0", "seed", "--phi-max", "0.66"]),
    ("diffusion", {"T": 2.5, "Tz": 1.5}, ["--T", "2.5", "--Tz", "1.5"]),
    ("diffusion", {"model": "gd99"}, ["--model", "gd99"]),
    ("mixture", {}, []),
    ("mixture", {"model": "gaussian"}, ["--model", "gaussian"]),
]


@pytest.mark.parametrize("name, kwargs, flags", CASES)
def test_theory_equals_the_cli(granular_program, name, kwargs, flags):
    phis, es = [0.05, 0.2, 0.41], [0.7, 0.93]
    want = cli_json(granular_program, "theory", name, "--phi", ",".join(map(repr, phis)),
                    "--e", ",".join(map(repr, es)), "--json", *flags)
    # The CLI's rows run over every (phi, e) pair, phi first; the module broadcasts arrays.
    phi = np.array(phis)[:, None]
    e = np.array(es)[None, :]
    got = getattr(granular.theory, name)(phi, e, **kwargs)
    assert list(got) == want["columns"]
    for column in want["columns"]:
        assert got[column].shape == (3, 2)
        values = [row[column] for row in want["rows"]]
        assert got[column].ravel().tolist() == values, column  # bit for bit


def test_theory_scalars_and_errors(granular_program):
    t = granular.theory.temperature(0.4, model="lsjc")["T*_LSJC"]
    assert t.shape == () and float(t) == cli_json(granular_program, "theory", "temperature", "--phi", "0.4",
                                                  "--model", "lsjc", "--json")["rows"][0]["T*_LSJC"]
    r = cli(granular_program, "theory", "temperature", "--phi", "0.7")
    with pytest.raises(ValueError) as err:
        granular.theory.temperature(0.7)
    assert r.returncode == 2 and r.stderr.strip() == "granular: error: " + str(err.value)
    with pytest.raises(TypeError, match="unexpected keyword argument 'modle'"):
        granular.theory.temperature(0.4, modle="lsjc")
    assert "Garzo" in granular.theory.temperature.__doc__  # the formula's source


def test_scene_errors_are_the_clis(granular_program, tmp_path):
    r = cli(granular_program, "run", DEFAULT, "--set", "particles.count=-5", "--out", str(tmp_path / "x"))
    with pytest.raises(granular.SceneError) as err:
        granular.Scene(DEFAULT, {"particles.count": -5})
    assert err.value.key == "particles.count"
    assert isinstance(err.value, ValueError)
    assert r.returncode == 2 and r.stderr.strip() == "granular: error: " + str(err.value)
    with pytest.raises(granular.SceneError) as err:
        granular.Scene(DEFAULT, {"particles.diameter": 4.8})  # a bare number for a length
    assert err.value.key == "particles.diameter"
    s = granular.Scene(DEFAULT, {"particles.count": 300, "particles.diameter": "5 mm", "particles.box_aspect": [1, 1, 2]})
    assert s.count == 300 and s.engine == "edmd" and "diameter = '5 mm'" in s.toml


def run_both(granular_program, tmp_path, scene, sets):
    """The same scene and overrides run by the CLI and by granular.run: both summaries, after
    checking that they agree field for field (all but the timing, which differs between runs)
    and that granular.run returns what it wrote to summary.json."""
    flags = []
    for k, v in sets.items():
        flags += ["--set", f"{k}={v}"]
    r = cli(granular_program, "run", scene, "--out", str(tmp_path / "cli"), "--quiet", *flags)
    assert r.returncode == 0, r.stderr
    want = json.load(open(tmp_path / "cli" / "summary.json"))
    got = granular.run(granular.Scene(scene, sets), out=str(tmp_path / "py"), progress=False)
    assert got == json.load(open(tmp_path / "py" / "summary.json"))
    for key in want:
        if "wall_time" in key or "per_second" in key:
            continue
        assert got[key] == want[key], key
    return want, got


def test_run_equals_the_cli(granular_program, tmp_path):
    _, got = run_both(granular_program, tmp_path, DEFAULT,
                      {"particles.count": 400, "run.equilibration_strain": 1, "run.duration_strain": 4,
                       "output.sample_interval_strain": 0.1})
    assert got["T_star"] > 0


def test_ctrl_c_stops_the_run_cleanly_and_the_gil_is_free(tmp_path):
    """SIGINT during granular.run: the run ends with a final checkpoint and Python gets
    KeyboardInterrupt; while it runs, other Python threads keep running (the GIL is released)."""
    script = f"""
import os, signal, sys, threading, time
import granular
ticks = [0]
def tick():
    while True:
        ticks[0] += 1
        time.sleep(0.01)
threading.Thread(target=tick, daemon=True).start()
threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
scene = granular.Scene({DEFAULT!r}, {{"particles.count": 2000, "run.duration_strain": 1e5}})
t0 = time.time()
try:
    granular.run(scene, out={str(tmp_path / "r")!r}, progress=False)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted after", round(time.time() - t0, 1), "s; ticks", ticks[0])
"""
    r = subprocess.run(["/usr/bin/python3", "-c", script], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    words = r.stdout.split()
    assert words[0] == "interrupted", r.stdout
    assert float(words[2]) < 30  # stops within a fraction of a second after the signal
    assert int(words[-1]) > 50   # the ticking thread ran during the run
    assert os.path.exists(tmp_path / "r" / "checkpoint.h5")


def test_analyze_equals_the_cli(granular_program, tmp_path):
    r = cli(granular_program, "run", DEFAULT, "--out", str(tmp_path / "r"), "--quiet", "--set", "particles.count=400",
            "--set", "run.equilibration_strain=0", "--set", "run.duration_strain=3",
            "--set", "output.snapshot_interval_strain=0.2", "--set", "output.sample_interval_strain=0.1")
    assert r.returncode == 0, r.stderr
    h5 = str(tmp_path / "r" / "trajectory.h5")
    for observable, kwargs, flags in [("profiles", {"layers": 6}, ["--layers", "6"]),
                                      ("q6", {}, []),
                                      ("msd", {"t_from": 0.5}, ["--from", "0.5"]),
                                      ("pdf", {"range": 8.0, "bins": 81}, ["--range", "8", "--bins", "81"])]:
        want = cli_json(granular_program, "analyze", h5, observable, "--json", *flags)
        got = granular.analyze(h5, observable, **kwargs)
        assert json.loads(json.dumps(got, default=lambda a: a.tolist())) == want, observable
    # A signal: a CSV time series, its PDF and Morlet transform.
    t = np.arange(512) * 0.002
    csv = tmp_path / "s.csv"
    csv.write_text("t,v\n" + "".join(f"{a!r},{np.sin(2 * np.pi * a / 0.05)!r}\n" for a in t))
    for observable in ("pdf", "cwt"):
        want = cli_json(granular_program, "analyze", str(csv), observable, "--json")
        got = granular.analyze(str(csv), observable)
        assert json.loads(json.dumps(got, default=lambda a: a.tolist())) == want, observable
    assert isinstance(granular.analyze(str(csv), "cwt")["ridge_period"], np.ndarray)
    with pytest.raises(TypeError, match="unexpected keyword argument 'layer'"):
        granular.analyze(h5, "profiles", layer=3)
    with pytest.raises(RuntimeError, match="unknown observable"):
        granular.analyze(h5, "velocity")


def test_contact_equals_the_cli(granular_program):
    for kwargs, flags in [({}, []),
                          ({"normal": "hertz", "hertz_damping": "restitution", "restitution": 0.84,
                            "tangential": "mindlin", "mu": 0.3, "tangential_speed": 0.5},
                           ["--normal", "hertz", "--hertz-damping", "restitution", "--restitution", "0.84",
                            "--tangential", "mindlin", "--mu", "0.3", "--tangential-speed", "0.5"]),
                          ({"wall": True, "integrator": "dopri5", "speed": 2.0},
                           ["--wall", "--integrator", "dopri5", "--speed", "2"])]:
        want = cli_json(granular_program, "contact", *flags)
        got = granular.contact(**kwargs)
        curve = got.pop("curve")
        want_curve = want.pop("curve")
        got.pop("wall_seconds")
        want.pop("wall_seconds")
        assert got == want
        for c in ("t", "delta", "fn", "fx", "fy", "fz"):
            assert curve[c].tolist() == [p[c] for p in want_curve], c
    r = cli(granular_program, "contact", "--kn", "-1")
    with pytest.raises(ValueError) as err:
        granular.contact(kn=-1.0)
    assert r.returncode == 2 and r.stderr.strip() == "granular: error: " + str(err.value)


OTHER_CASES = [
    # (quantity, python positional rows, python kwargs, CLI flags)
    ("mixing", [np.array([-0.4, 0.0, 0.3])], {"D": 0.05, "sigma_star": 0.03, "t": 12.0},
     ["--z", "-0.4,0.0,0.3", "--D", "0.05", "--sigma-star", "0.03", "--t", "12"]),
    ("mixing", [], {"D": 0.05, "sigma_star": 0.03, "geometry": "periodic"},
     ["--D", "0.05", "--sigma-star", "0.03", "--geometry", "periodic"]),
    ("cooling", [np.array([0.0, 1.0, 5.0])], {"phi": 0.3, "e": 0.8, "no_sonine": True},
     ["--t", "0,1,5", "--phi", "0.3", "--e", "0.8", "--no-sonine"]),
    ("contact", [], {"law": "kelvin", "V": np.array([0.5, 1.0, 2.0]), "wall": True},
     ["--law", "kelvin", "--V", "0.5,1,2", "--wall"]),
    ("drift_diffusion", [], {"times": [0.0, 20.0, 60.0], "cells": 40, "Tc": 1.5},
     ["--times", "0,20,60", "--cells", "40", "--Tc", "1.5"]),
]


@pytest.mark.parametrize("name, rows, kwargs, flags", OTHER_CASES)
def test_other_theory_quantities_equal_the_cli(granular_program, name, rows, kwargs, flags):
    want = cli_json(granular_program, "theory", name.replace("_", "-"), "--json", *flags)
    got = getattr(granular.theory, name)(*rows, **kwargs)
    assert list(got) == want["columns"]
    for column in want["columns"]:
        values = [row[column] for row in want["rows"]]
        np.testing.assert_array_equal(got[column].ravel(), np.array(values, dtype=float), err_msg=column)


def test_contact_curve_and_missing_arguments(granular_program):
    r = cli(granular_program, "theory", "contact", "--law", "hertz", "--V", "1", "--curve", "--json")
    tables = [json.loads(t) for t in r.stdout.replace("}\n{", "}\n\x00{").split("\x00")]
    got = granular.theory.contact(V=1.0, curve=True)
    curve = got["more"][0]
    for column in tables[1]["columns"]:
        assert curve[column].tolist() == [row[column] for row in tables[1]["rows"]], column
    with pytest.raises(TypeError, match="missing required argument 'D'"):
        granular.theory.mixing(0.1, sigma_star=0.03)
    with pytest.raises(TypeError, match="missing required argument 'phi'"):
        granular.theory.temperature()


def test_dem_run_equals_the_cli(granular_program, tmp_path):
    """The DEM engine through granular.run: the loaded-wall bed, shortened."""
    _, got = run_both(granular_program, tmp_path, os.path.join(SRC, "data", "scenes", "bounded_dem_loaded.toml"),
                      {"run.equilibration_strain": 0.05, "run.duration_strain": 0.1,
                       "output.sample_interval_strain": 0.01})
    assert got["engine"] == "dem"


def test_run_messages_go_to_python_stderr(capsys):
    """Progress lines and warnings reach sys.stderr, which notebooks show."""
    scene = granular.Scene(DEFAULT, {"particles.count": 300, "run.equilibration_strain": 0,
                                     "run.duration_strain": 2, "output.progress_interval": "0.001 s"})
    granular.run(scene, progress=True)
    err = capsys.readouterr().err
    assert "[granular] t* " in err and "collisions/s" in err, err
