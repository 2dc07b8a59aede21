#!/usr/bin/python3
"""Plot the DEM speed-against-error table of dem_speed_error (CSV on stdin or a file).

Usage: dem_speed_error > se.csv; /usr/bin/python3 plot_dem_speed_error.py se.csv out.png
One panel per case: relative error of e (binary) or of T* (packing) against force evaluations,
for velocity Verlet, fixed-step Dormand-Prince and adaptive Dormand-Prince.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src = open(sys.argv[1]) if len(sys.argv) > 1 else sys.stdin
    out = sys.argv[2] if len(sys.argv) > 2 else "dem_speed_error.png"
    rows = list(csv.DictReader(src))
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(4 * len(cases), 3.6), squeeze=False)
    for ax, case in zip(axes[0], cases):
        key = "err_e" if case.startswith("binary") else "err_tc"
        label = "|e/e_ref - 1|" if case.startswith("binary") else "|T*/T*_ref - 1|"
        for name, pick in [
            ("Verlet", lambda r: r["integrator"] == "verlet"),
            ("DP5 fixed", lambda r: r["integrator"] == "dopri5" and float(r["rtol"]) == 0),
            ("DP5 adaptive", lambda r: r["integrator"] == "dopri5" and float(r["rtol"]) > 0),
        ]:
            sel = [r for r in rows if r["case"] == case and pick(r) and r[key]]
            xs = [float(r["force_evaluations"]) for r in sel]
            ys = [max(float(r[key]), 1e-16) for r in sel]
            if xs:
                ax.loglog(xs, ys, "o-", label=name)
        ax.set_title(case)
        ax.set_xlabel("force evaluations")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
