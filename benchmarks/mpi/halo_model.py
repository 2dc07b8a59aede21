#!/usr/bin/python3
"""Halo (ghost) volume, message count and a scaling model for a domain-decomposed DEM engine,
the numbers behind sim/dem/DESIGN-MPI.md.

Ghosts are counted on particle positions, not estimated: N points uniform in a periodic box at
the solid fraction of the sheared packing (phi = 0.586); each rank owns a brick of the box
(P = px py pz, the split with the least surface), and a particle is a ghost for every other brick
within r_ghost = sigma + skin of it (1.3 sigma, the neighbour list's r_list), so a particle near a
face counts once, near an edge three times, near a corner seven times. Under Lees-Edwards shear
LAMMPS-style deforming (tilted) bricks need a thicker shell across the x faces, by
sqrt(1 + (xz/Lz)^2) <= sqrt(1.25) at the largest tilt before a flip; that case is counted too.
Uniform points have the packing's density but not its structure; the counts of ghosts scale
with the density alone (checked: the count agrees with the shell volume times the density).

The step-time model (per rank, one velocity-Verlet step):
    t(P) = c (N/P) + kappa g + 6 (alpha + 72 g_face / beta) + alpha log2(P)
- c: the single-rank cost per particle-step, LAMMPS on this machine (Hertz-Mindlin, mu = 0.4,
  10,187 beads, phi = 0.586: 5.34e6 particle-steps/s, `sim/dem/README.md` "Performance");
- kappa: the cost per ghost, calibrated so that the model gives LAMMPS's measured 2-rank speed
  (1.03e7 particle-steps/s) and clipped at 0 (a speed-up at the ideal leaves no room for it);
  LAMMPS computes a cross-rank pair once (Newton's third law on, a reverse exchange of forces);
- "newton on" (LAMMPS's way, the design's choice): each cross-rank pair computed once, plus a
  reverse exchange of six messages per step carrying force, torque and the tangential spring
  of the ghosts (9 doubles);
- "newton off": cross-rank pairs computed on both sides (no reverse exchange, the contact
  history the same on both): half a particle-step more per ghost;
- six messages per step (three stages of two, as LAMMPS exchanges), each carrying a face's
  ghosts with 9 doubles (position, velocity, spin) = 72 bytes;
- alpha, beta: one-way latency and bandwidth from pingpong.c on this machine (2 ranks);
- one all-reduce per step (the loaded wall's force, the list-rebuild test): log2(P) latencies.
Usage: halo_model.py --alpha-us A --beta-MBps B [--lammps-1 5.34e6] [--lammps-2 1.03e7]
"""
import argparse
import math

import numpy as np

PHI = 0.586
R_GHOST = 1.3


def split(p):
    """Brick counts (px, py, pz), px py pz = p, with the least surface in a cube."""
    best = None
    for px in range(1, p + 1):
        if p % px:
            continue
        for py in range(1, p // px + 1):
            if (p // px) % py:
                continue
            pz = p // px // py
            surface = px + py + pz  # faces per unit edge of a cube split this way
            if best is None or surface < best[0]:
                best = (surface, (px, py, pz))
    return best[1]


def ghosts(n, p, rng, tilt_factor=1.0, sample=2_000_000):
    """Mean ghosts per rank and the ghosts of one face, counted on uniform points."""
    edge = (n * math.pi / 6.0 / PHI) ** (1.0 / 3.0)
    px, py, pz = split(p)
    m = min(n, sample)  # count on a sample, scale to n (uniform: exact in expectation)
    x = rng.random((m, 3)) * edge
    counts = np.ones(m)
    face = 0.0
    for d, (parts, thick) in enumerate(((px, R_GHOST * tilt_factor), (py, R_GHOST), (pz, R_GHOST))):
        if parts == 1:
            continue
        w = edge / parts
        u = np.mod(x[:, d], w)
        near = (u < thick).astype(float) + (w - u < thick).astype(float)
        counts *= 1.0 + near
        face = max(face, float(np.mean(u < thick)) * n / p)  # ghosts sent through one face
    total = float(np.sum(counts - 1.0)) * n / m
    return total / p, face, (px, py, pz), edge


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--alpha-us", type=float, required=True, help="one-way latency, microseconds")
    ap.add_argument("--beta-MBps", type=float, required=True, help="bandwidth, MB/s")
    ap.add_argument("--lammps-1", type=float, default=5.34e6, help="LAMMPS 1 rank, particle-steps/s")
    ap.add_argument("--lammps-2", type=float, default=1.03e7, help="LAMMPS 2 ranks, particle-steps/s")
    ap.add_argument("--n-lammps", type=int, default=10_187, help="beads of the LAMMPS runs")
    a = ap.parse_args()
    rng = np.random.default_rng(2002)
    alpha, beta = a.alpha_us * 1e-6, a.beta_MBps * 1e6
    c = 1.0 / a.lammps_1
    n0 = a.n_lammps
    g2, face2, _, _ = ghosts(n0, 2, rng)
    comm = lambda p, face: 6 * (alpha + 72.0 * face / beta) + alpha * math.log2(p)
    fit = (n0 / a.lammps_2 - c * n0 / 2 - comm(2, face2)) / g2
    # Two noisy speeds fix one number; a 2-rank speed-up at (or above) the ideal gives a fit <= 0,
    # i.e. no measurable cost per ghost: kappa is then 0, the optimistic end.
    kappa = max(fit, 0.0)
    print("# calibration: c = %.1f ns per particle-step; LAMMPS 2-rank %.3g (%.2fx of 1 rank) "
          "gives %.1f ns per ghost, kappa = %.1f ns; alpha %.2f us, beta %.0f MB/s" % (
              1e9 * c, a.lammps_2, a.lammps_2 / a.lammps_1, 1e9 * fit, 1e9 * kappa, a.alpha_us,
              a.beta_MBps))

    def step_time(n, p, g, face, newton_on=True):
        if p == 1:
            return c * n
        if newton_on:  # the reverse exchange: six more messages of 72 bytes per ghost
            return c * n / p + kappa * g + comm(p, face) + 6 * (alpha + 72.0 * face / beta)
        return c * n / p + (kappa + 0.5 * c) * g + comm(p, face)

    print("# strong scaling; ghosts per rank (sheared: tilted bricks at the largest tilt)")
    print("%9s %6s %10s %8s %8s %8s %10s %10s %10s" % ("N", "P", "bricks", "N/P", "ghosts",
                                                      "sheared", "t_ms", "eff", "eff_n_off"))
    for n in (10_000, 100_000, 1_000_000):
        for p in (1, 2, 8, 64, 512, 1000):
            if n / p < 100:
                continue
            g, _, bricks, _ = ghosts(n, p, rng)
            gs, faces, _, _ = ghosts(n, p, rng, tilt_factor=math.sqrt(1.25))
            t = step_time(n, p, gs, faces)
            td = step_time(n, p, gs, faces, newton_on=False)
            print("%9d %6d %10s %8.0f %8.0f %8.0f %10.4f %10.2f %10.2f" % (
                n, p, "x".join(map(str, bricks)), n / p, g, gs, 1e3 * t, c * n / p / t, c * n / p / td))
    print("# weak scaling, 10^4 particles per rank")
    for p in (1, 8, 64, 512, 1000):
        n = 10_000 * p
        gs, faces, bricks, _ = ghosts(n, p, rng, tilt_factor=math.sqrt(1.25), sample=400_000)
        t = step_time(n, p, gs, faces)
        td = step_time(n, p, gs, faces, newton_on=False)
        print("%9d %6d %10s ghosts/rank %6.0f  t_step %.4f ms  eff %.2f  eff_newton_off %.2f" % (
            n, p, "x".join(map(str, bricks)), gs, 1e3 * t, c * 10_000 / t, c * 10_000 / td))


if __name__ == "__main__":
    main()
