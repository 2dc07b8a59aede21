#!/usr/bin/python3
"""Choose the run length (and N) for a target standard error from one short pilot run.

The statistical error of a time average falls as 1/sqrt(production length) once the run is
longer than the quantity's correlation time, so a pilot run's summary.json gives the error after
one strain unit, s1 = err * sqrt(strain), and the production a target relative error eps needs:

    strain(eps) = (s1 / (eps * value))^2,   wall time = strain * (pilot wall s per strain).

The error of T* also falls as 1/sqrt(N) at fixed strain, while the cost per strain grows as N,
so at a fixed wall time a larger N buys little for T* (benchmarks/README.md, "Speed against
error"); choose N for the physics (finite-size effects, D_z* needs a box several correlation
lengths tall), then the length for the error.

Usage: /usr/bin/python3 data/examples/plan_run.py PILOT/summary.json [--target 0.001] [--key T_star]

Example (the default scene with 10^4 grains, 20 strain units of production):
    granular run data/scenes/default.toml --set run.duration_strain=20 --out pilot
    /usr/bin/python3 data/examples/plan_run.py pilot/summary.json --target 0.001
"""
import argparse
import json
import math
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("summary", help="summary.json of a pilot run")
    ap.add_argument("--target", type=float, default=0.001, help="relative standard error")
    ap.add_argument("--key", default="T_star", help="averaged quantity of summary.json")
    a = ap.parse_args()
    s = json.load(open(a.summary))
    value, err = s.get(a.key), s.get(a.key + "_err")
    if value is None or err is None or value == 0.0:
        print(f"{a.summary}: no {a.key} with an error (is the pilot run long enough?)",
              file=sys.stderr)
        return 1
    strain = s["production_time_star"]
    wall = s.get("production_wall_time_s", s["wall_time_s"])
    info = s.get("error_analysis", {}).get("quantities", {}).get(a.key, {})
    s1 = err / abs(value) * math.sqrt(strain)
    need = (s1 / a.target) ** 2
    print(f"{a.key} = {value:.6g} +- {err:.2g} ({100 * err / abs(value):.3g} %) after "
          f"{strain:.4g} strain units of production, {wall:.3g} s of wall time")
    if info and not info.get("converged", True):
        print("warning: the pilot's blocking analysis found no plateau, so its error and this "
              "plan are lower bounds; run a longer pilot", file=sys.stderr)
    print(f"relative error after one strain unit: {s1:.3g}")
    print(f"for {100 * a.target:.3g} %: about {need:.4g} strain units of production "
          f"(run.duration_strain), about {need * wall / strain:.3g} s on this machine")
    return 0


if __name__ == "__main__":
    sys.exit(main())
