#!/usr/bin/python3
"""Converts a granular DEM bench state (benchmarks/dem_bench_state.hpp, written by
dem_bench_state) to a LAMMPS data file (atom_style sphere, SI units, triclinic box).

The Lees-Edwards images of the state are the lattice (Lx,0,0), (0,Ly,0), (d,0,Lz) with d the LE
offset, which is LAMMPS's triclinic box with tilt xz = d (LAMMPS 2021 wants |xz| <= Lx/2, so d is
taken modulo Lx into [-Lx/2, Lx/2); fix deform ... flip yes handles later flips). The box keeps
the state's origin ([-L/2, L/2) per axis), so the lab-frame velocities (streaming u_x = gamma_dot z,
zero at z = 0) need no change; x is re-wrapped into the tilted cell (whole Lx shifts at fixed z).
Usage: state_to_lammps.py STATE.txt OUT.data
"""
import sys

import numpy as np


def read_state(path):
    head = {}
    with open(path) as f:
        first = f.readline()
        if not first.startswith("# granular-dem-bench-state v1"):
            sys.exit(f"{path}: not a granular-dem-bench-state v1 file")
        for _ in range(8):
            key, *vals = f.readline().split()
            head[key] = vals
        data = np.loadtxt(f)
    n = int(head["N"][0])
    if data.shape != (n, 9):
        sys.exit(f"{path}: expected {n} x 9 numbers, got {data.shape}")
    return head, data


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    head, a = read_state(sys.argv[1])
    sigma = float(head["sigma_m"][0])
    g = float(head["shear_rate_per_s"][0])
    L = np.array([float(v) for v in head["box"]]) * sigma
    d = float(head["le_offset"][0]) * sigma
    d -= L[0] * np.floor(d / L[0] + 0.5)          # [-Lx/2, Lx/2)
    x = a[:, 0:3] * sigma
    v = a[:, 3:6] * sigma * g                      # reduced velocity unit sigma gamma_dot
    w = a[:, 6:9] * g                              # reduced spin unit gamma_dot
    lo = -0.5 * L
    fz = (x[:, 2] - lo[2]) / L[2]
    fx = (x[:, 0] - lo[0] - d * fz) / L[0]
    x[:, 0] -= L[0] * np.floor(fx)
    fy = (x[:, 1] - lo[1]) / L[1]
    x[:, 1] -= L[1] * np.floor(fy)
    if np.any(fz < 0) or np.any(fz >= 1):
        sys.exit("z outside [-Lz/2, Lz/2): state not wrapped")
    n = len(a)
    with open(sys.argv[2], "w") as f:
        f.write(f"LAMMPS data from {sys.argv[1]} (strain {head['strain'][0]}, "
                f"tangential {head['tangential'][0]}, t* {head['time'][0]})\n\n")
        f.write(f"{n} atoms\n1 atom types\n\n")
        f.write(f"{lo[0]:.17g} {-lo[0]:.17g} xlo xhi\n{lo[1]:.17g} {-lo[1]:.17g} ylo yhi\n")
        f.write(f"{lo[2]:.17g} {-lo[2]:.17g} zlo zhi\n0 {d:.17g} 0 xy xz yz\n\n")
        f.write("Atoms # sphere\n\n")
        for i in range(n):
            f.write(f"{i + 1} 1 {sigma:.17g} 2500 {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}\n")
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write(f"{i + 1} {v[i, 0]:.17g} {v[i, 1]:.17g} {v[i, 2]:.17g} "
                    f"{w[i, 0]:.17g} {w[i, 1]:.17g} {w[i, 2]:.17g}\n")
    print(f"wrote {sys.argv[2]}: {n} atoms, box {L} m, xz tilt {d:.6g} m "
          f"(LE offset), peculiar v_rms {np.sqrt(np.mean((v[:, 0] - g * x[:, 2])**2 + v[:, 1]**2 + v[:, 2]**2)):.4g} m/s")


if __name__ == "__main__":
    main()
