#!/usr/bin/python3
"""Sweep the solid fraction from Python: run the event-driven engine at each phi and plot the
measured T* with its standard error against the kinetic-theory curves (Fig. 2b of the paper).

Everything happens in this process through the `granular` module (the same engines and theory as
the `granular` program): granular.Scene loads the default scene with overrides, granular.run
returns each run's summary as a dict, and granular.theory.temperature evaluates the theory on a
NumPy array of phi.

Usage (from the build tree):
    PYTHONPATH=build/release/python /usr/bin/python3 data/examples/phi_sweep.py [--out DIR]
    [--quick]
--quick runs 500 grains for 5 + 10 strain units (a smoke test, seconds); the default is 4000
grains for 20 + 60 strain units at each of six solid fractions (a few minutes on one core).
"""
import argparse
import os
import sys

import numpy as np

import granular

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="phi_sweep", help="directory for the runs and the figure")
    ap.add_argument("--quick", action="store_true", help="a few seconds: small and short runs")
    a = ap.parse_args()
    phis = [0.1, 0.25, 0.4] if a.quick else [0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
    count, equilibration, duration = (500, 5, 10) if a.quick else (4000, 20, 60)
    os.makedirs(a.out, exist_ok=True)
    measured, errors = [], []
    for phi in phis:
        scene = granular.Scene(os.path.join(SRC, "data", "scenes", "default.toml"), {
            "particles.count": count, "particles.solid_fraction": phi,
            "run.equilibration_strain": equilibration, "run.duration_strain": duration,
            "output.snapshot_interval_strain": 0, "output.checkpoint_interval_strain": 0})
        s = granular.run(scene, out=os.path.join(a.out, f"phi{phi:.2f}"), progress=False, force=True)
        measured.append(s["T_star"])
        errors.append(s["T_star_err"])
        print(f"phi = {phi:.2f}: T* = {s['T_star']:.4g} +- {s['T_star_err']:.2g} "
              f"({s['collisions']} collisions)")

    # The paper's restitution depends on the impact speed; the theory takes one e: that of the
    # mean impact speed is what the validation suite uses, here the scene's e0 for a first look.
    grid = np.linspace(0.02, 0.55, 100)
    theory = granular.theory.temperature(grid, 0.93)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for column, style in (("T*_LSJC", "-"), ("T*_GD99", "--"), ("T*_gaussian", ":")):
        ax.plot(grid, theory[column], style, color="k", lw=1, label=column.replace("T*_", "theory, ") + " (e = 0.93)")
    ax.errorbar(phis, measured, yerr=errors, fmt="o", color="C3", ms=4, capsize=2,
                label=f"event-driven, N = {count}, e(Vn) with e0 = 0.93")
    ax.set_xlabel("solid fraction phi")
    ax.set_ylabel("T* = T/(sigma gamma_dot)^2")
    ax.set_yscale("log")
    ax.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    path = os.path.join(a.out, "phi_sweep.png")
    fig.savefig(path, dpi=120)
    print("figure:", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
