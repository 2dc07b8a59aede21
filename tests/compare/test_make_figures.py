"""The report's figure script on a folder of run records: DEM cluster runs (Fig. 9) get the
cluster figure and no hard-sphere figures; a hard-sphere run gets the Sec. III figures."""
import json
import os
import subprocess

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "compare", "report", "make_figures.py")


def write_records(out, runs):
    os.makedirs(out / "runs")
    cases = []
    for key, record in runs.items():
        (out / "runs" / f"{key}.json").write_text(json.dumps(record))
        cases.append({"name": f"case_{key}", "run": key})
    (out / "report_cases.json").write_text(json.dumps(cases))


def dem_run(tangential):
    return {"measurements": {"T_star": {"value": 1.0, "error": 0.01}},
            "scene_info": {"engine": "dem", "bounded": False, "tangential": tangential,
                           "solid_fraction": 0.586, "n_particles": 1000, "rough": False,
                           "restitution": "constant", "e0": 1.0},
            "arrays": {"clusters": {"samples": 10, "size_count": [0, 900, 40, 6, 1],
                                    "mean_kappa2": [0, 0, 1.0, 0.6, 0.5]}}}


def figures(out, clean=True):
    r = subprocess.run(["/usr/bin/python3", SCRIPT, str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    if clean:  # no plot of a series without finite values
        assert "All-NaN" not in r.stderr, r.stderr
    return sorted(f for f in os.listdir(out) if f.endswith(".png"))


def test_dem_runs_alone_draw_the_cluster_figure_only(tmp_path):
    write_records(tmp_path, {"a": dem_run("none"), "b": dem_run("eq20")})
    assert figures(tmp_path) == ["fig09_clusters.png"]


def test_a_hard_sphere_run_beside_them_gets_the_section_iii_figures(tmp_path):
    ed = {"measurements": {"T_star": {"value": 2.0, "error": 0.01}},
          "scene_info": {"engine": "edmd", "bounded": False, "solid_fraction": 0.2, "rough": False,
                         "restitution": "constant", "e0": 0.93, "n_particles": 1000},
          "arrays": {}}
    write_records(tmp_path, {"a": dem_run("none"), "e": ed})
    made = figures(tmp_path, clean=False)  # this sparse record leaves some panels empty
    assert "fig09_clusters.png" in made and "fig2b_temperature.png" in made, made
