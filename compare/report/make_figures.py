#!/usr/bin/python3
"""Figures of the validation report (run by `granular validate`; also by hand):

    /usr/bin/python3 compare/report/make_figures.py OUT

Reads OUT/report_cases.json (cases of the last `granular validate` call and their run keys),
OUT/cases/<name>.json (case results), OUT/runs/<key>.json (run records: measurements and arrays)
and OUT/theory_curves.json (kinetic-theory curves computed by the C++ side), and writes
OUT/fig*.png following the paper's figures (Zamankhan et al., PRE 66, 021303 (2002), Sec. III).
Reduced units: T* = T/(sigma gamma_dot)^2, D* = D/(sigma^2 gamma_dot), t* = gamma_dot t.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import ticker  # noqa: E402


def load(path, default=None):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return default


def val(m):
    """(value, error) of a measurement dict; None for missing values."""
    if not m:
        return None, None
    return m.get("value"), m.get("error")


def nan_none(values):
    """Empty layers store null (no grains): NaN, which matplotlib leaves out."""
    return [float("nan") if v is None else v for v in values]


def law_key(info):
    if info.get("restitution") == "impact_velocity":
        return "impact_velocity e0=%s V0*=%s" % (format(info["e0"], "g"), format(info["V0_star"], ".4g"))
    return "constant e=%s" % format(info["e0"], "g")


def series_of(info):
    """Series label, marker and colour, following the paper's Fig. 2b legend."""
    label, marker, colour = _series_of(info)
    if info.get("restitution") == "impact_velocity" and abs(info.get("V0_star", 52.083) - 52.083) > 0.1:
        label += ", gamma_dot = %.3g 1/s" % (2.0 * 52.0833 / info["V0_star"])
    return label, marker, colour


def _series_of(info):
    e0 = info.get("e0")
    if info.get("rough"):
        if abs(e0 - 0.84) < 1e-9:
            return "rough glass (0.84, 0.41, 0)", "v", "tab:purple"
        return "rough steel (0.93, 0.123, 0.4)", "D", "tab:green"
    if info.get("restitution") == "constant":
        return "smooth, constant e = %g" % e0, "P", "tab:orange"
    if abs(e0 - 0.84) < 1e-9:
        return "smooth, e0 = 0.84, e(Vn)", "^", "tab:red"
    return "smooth, e0 = %g, e(Vn)" % e0, "s", "tab:blue"


def law_colour(key, curves):
    c = curves.get(key, {})
    if not c.get("velocity_dependent", False):
        return "tab:orange"
    return "tab:red" if abs(c.get("e0", 0) - 0.84) < 1e-9 else "tab:blue"


def bounded_profiles(bounded, save):
    """Fig. 10: layer profiles across the gap (solid fraction, mean velocity, temperature)."""
    if not bounded:
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.2))
    for key, r in sorted(bounded.items()):
        p = r.get("arrays", {}).get("profile")
        if not p:
            continue
        lz = p["lz"]
        z = [x / lz for x in p["z"]]
        lab = run_label(r)
        axes[0].errorbar(z, nan_none(p["solid_fraction"]["mean"]),
                         yerr=nan_none(p["solid_fraction"]["error"]), fmt="o-", ms=3, lw=0.8,
                         label=lab)
        axes[1].errorbar(z, [v / lz for v in nan_none(p["velocity_x"]["mean"])],
                         yerr=[e / lz for e in nan_none(p["velocity_x"]["error"])], fmt="o", ms=3,
                         label=lab)
        axes[2].errorbar(z, nan_none(p["T"]["mean"]), yerr=nan_none(p["T"]["error"]), fmt="o-",
                         ms=3, lw=0.8, label="T*: " + lab)
    axes[1].plot([-0.5, 0.5], [-0.5, 0.5], "k-", lw=0.8, label="no-slip line between the walls")
    for ax, name in zip(axes, ("solid fraction (grains)", "<v_x> / (V_top - V_bottom)", "T*")):
        ax.set_xlabel("z / L_z (walls at -1/2 and +1/2)")
        ax.set_ylabel(name)
        ax.legend(fontsize=6)
    fig.suptitle("Figs. 10-12: layer profiles between rough walls (wall slip, hottest at the walls)")
    save(fig, "fig10_bounded_profiles.png")


def bounded_light_profiles(bounded, save):
    """Fig. 10 c: light-particle fraction across the gap against the drift-diffusion Eq. 25."""
    runs = runs_with(bounded, "mixing_theory")
    if not runs:
        return
    fig, ax = plt.subplots(1, 1, figsize=(6, 4.2))
    for key, r in runs:
        a = r["arrays"]["mixing_theory"]
        z = [x / a["lz"] for x in a["z"]]
        info = r["scene_info"]
        for n, t in enumerate(a["times"]):
            c = "C%d" % n
            ax.plot(z, t["measured"], "o", ms=3, color=c,
                    label="simulation t* = %g (phi = %g)" % (t["t"], info["solid_fraction"]))
            ax.plot(z, t["theory"], "-", lw=1, color=c, label="Eq. 25, rms diff. %.3f" % t["rms"])
    ax.set_xlabel("z / L_z (walls at -1/2 and +1/2)")
    ax.set_ylabel("light-particle fraction")
    ax.set_title("Fig. 10 c: light grains (upper half at t = 0) against Eq. 25")
    ax.legend(fontsize=6)
    save(fig, "fig10c_light_profiles.png")


def bounded_structure(bounded, save):
    """Figs. 10-13: layering between the walls (centre density, S(k_z)) and Q6 sqrt(N_b)(t)."""
    runs = runs_with(bounded, "structure_factor")
    if not runs:
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for n, (key, r) in enumerate(runs):
        a = r["arrays"]
        lab = run_label(r)
        c = a.get("centre_density")
        if c and c.get("samples"):
            z = [x / c["lz"] for x in c["z"]]
            axes[0].plot(z, [v + 1.0 * n for v in c["centre_solid_fraction"]], lw=0.6, label=lab)
        sf = a["structure_factor"]
        axes[1].errorbar(sf["k"], sf["S"]["mean"], yerr=sf["S"]["error"], fmt="o-", ms=2, lw=0.6,
                         label=lab)
        q = a.get("q6", {})
        if q.get("t"):
            axes[2].plot(q["t"], q["q6_sqrt_nb"], lw=0.8, label=lab)
    axes[0].set_xlabel("z / L_z (walls at -1/2 and +1/2)")
    axes[0].set_ylabel("centre solid fraction n(z) pi sigma^3/6 (runs offset by 1)")
    axes[1].set_xlabel("k_z sigma")
    axes[1].set_ylabel("S(k_z)")
    axes[1].set_yscale("log")
    axes[1].axhline(1.0, color="k", lw=0.5)
    axes[2].set_xlabel("t* (production)")
    axes[2].set_ylabel("Q6 sqrt(N_b), whole gap")
    axes[2].set_yscale("log")
    for ax in axes:
        ax.legend(fontsize=6)
    fig.suptitle("Figs. 10-13: layering and bond order between rough walls")
    save(fig, "fig12_bounded_structure.png")


def readable_log_axes(fig):
    """Log axes spanning fewer than three decades get labelled ticks at 1, 2 and 5 times each
    power of ten (matplotlib labels only the powers, which leaves one or two labels on such an
    axis and values that cannot be read off)."""
    for ax in fig.axes:
        for axis, scale, lim in ((ax.xaxis, ax.get_xscale(), ax.get_xlim()),
                                 (ax.yaxis, ax.get_yscale(), ax.get_ylim())):
            lo, hi = sorted(lim)
            if scale != "log" or lo <= 0 or math.log10(hi / lo) >= 3:
                continue
            axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: "%g" % v))
            axis.set_minor_formatter(ticker.NullFormatter())


def runs_with(bounded, array):
    """The bounded runs whose records hold `array`, by key."""
    return [(k, r) for k, r in sorted(bounded.items()) if r.get("arrays", {}).get(array)]


def panel_grid(n, width, height):
    """A figure of n panels, three per row, and its first n axes (the spare ones hidden)."""
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False)
    axes = list(axes.flat)
    for ax in axes[n:]:
        ax.axis("off")
    return fig, axes[:n]


def run_label(r):
    info = r["scene_info"]
    return "phi = %g, e0 = %g, N = %d" % (info["solid_fraction"], info["e0"], info["n_particles"])


def bounded_wall_signal(bounded, save):
    """Figs. 10 a and 14: the wall-stress signal P*(t) of both walls from t = 0."""
    runs = runs_with(bounded, "wall_signal")
    if not runs:
        return
    # A third, empty panel holds the legend: with a dozen runs it would cover the curves.
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4), gridspec_kw={"width_ratios": [1, 1, 0.45]})
    colours = plt.get_cmap("tab20")
    for n, (key, r) in enumerate(runs):
        w = r["arrays"]["wall_signal"]
        c = colours(n % 20)
        lab = run_label(r) + ", bins of %g" % w["bin"]
        axes[0].plot(w["t"], w["P_zz_top"], "-", lw=0.6, color=c, label=lab)
        axes[0].plot(w["t"], w["P_zz_bottom"], ":", lw=0.6, color=c)
        axes[1].plot(w["t"], [-v for v in w["P_xz_top"]], "-", lw=0.6, color=c, label=lab)
        for ax in axes[:2]:
            ax.axvline(w["production_start"], color=c, lw=0.5, ls="--")
    axes[0].set_ylabel("P*_zz (solid: top, dotted: bottom wall)")
    axes[1].set_ylabel("-P*_xz, top wall")
    for ax in axes[:2]:
        ax.set_xlabel("t* from the start (dashed: production starts)")
        ax.set_yscale("log")
    handles, labels = axes[1].get_legend_handles_labels()
    axes[2].axis("off")
    axes[2].legend(handles, labels, loc="center left", fontsize=6, frameon=False)
    fig.suptitle("Figs. 10 a and 14: wall stress P*(t) = P/(rho sigma^2 gamma_dot^2) between rough walls")
    save(fig, "fig14_wall_stress.png")


def bounded_stick_slip(bounded, save):
    """Fig. 20 (DEM stage): a loaded, spring-driven top wall's spring stress and the bottom
    wall's P*_zz against t*, with the slip phases found in the spring force shaded."""
    runs = [(k, r) for k, r in runs_with(bounded, "wall_signal")
            if "spring_star" in r["arrays"]["wall_signal"]]
    if not runs:
        return
    fig, axes = plt.subplots(len(runs), 1, figsize=(12, 3.6 * len(runs)), squeeze=False)
    for ax, (key, r) in zip(axes[:, 0], runs):
        w = r["arrays"]["wall_signal"]
        ax.plot(w["t"], w["spring_star"], "-", lw=0.8, color="C0", label="spring stress (top wall)")
        ax.plot(w["t"], [-v for v in w["P_xz_top"]], "-", lw=0.5, color="C1",
                label="-P*_xz on the top wall")
        ax2 = ax.twinx()
        ax2.plot(w["t"], w["P_zz_bottom"], "-", lw=0.5, color="C2")
        ax2.set_ylabel("P*_zz, bottom wall", color="C2")
        for a, b in zip(w.get("slip_start", []), w.get("slip_end", [])):
            ax.axvspan(a, b, color="0.85", lw=0)
        ax.axvline(w["production_start"], color="k", lw=0.5, ls="--")
        ax.set_xlabel("t* (grey: slips of the spring force; dashed: production starts)")
        ax.set_ylabel("stress, P* units")
        ax.set_title("%s: %d slips" % (run_label(r), len(w.get("slip_start", []))), fontsize=8)
        ax.legend(fontsize=6, loc="upper left")
    fig.suptitle("Fig. 20: stick-slip of the loaded, spring-driven top wall")
    save(fig, "fig20_stick_slip.png")


def bounded_projections(bounded, save):
    """Figs. 12 and 14: the grains' final positions projected on the y-z plane."""
    runs = runs_with(bounded, "yz_projection")
    if not runs:
        return
    fig, axes = plt.subplots(1, len(runs), figsize=(max(7.0, 3.6 * len(runs)), 4.6), squeeze=False)
    for ax, (key, r) in zip(axes[0], runs):
        p = r["arrays"]["yz_projection"]
        ax.scatter(p["y"], p["z"], s=0.8, c="k", marker=".", linewidths=0)
        ax.set_xlim(-0.5 * p["ly"], 0.5 * p["ly"])
        ax.set_ylim(-0.5 * p["lz"], 0.5 * p["lz"])
        ax.set_aspect("equal")
        ax.set_xlabel("y / sigma")
        ax.set_ylabel("z / sigma (walls at the edges)")
        ax.set_title(run_label(r), fontsize=7)
    fig.suptitle("Figs. 12 and 14: yz projections of the final state (layers show as lines)")
    save(fig, "fig12_yz_projections.png")


def bounded_stress_pdf(bounded, save):
    """Figs. 16-18: PDF of the top wall's P*_zz with its Gaussian and exponential fits."""
    runs = runs_with(bounded, "wall_stress_pdf")
    if not runs:
        return
    fig, axes = panel_grid(len(runs), 4.4, 3.6)
    for ax, (key, r) in zip(axes, runs):
        p = r["arrays"]["wall_stress_pdf"]
        e = p["edges"]
        c = [0.5 * (a + b) for a, b in zip(e[:-1], e[1:])]
        ax.plot(c, p["density"], "ko", ms=3, label="simulation (%d bins of P*)" % p["samples"])
        g, x = p["gaussian"], p["exponential"]
        fine = [e[0] + (e[-1] - e[0]) * i / 200.0 for i in range(201)]
        ax.plot(fine, [math.exp(-0.5 * ((v - g["mu"]) / g["sigma"]) ** 2) /
                       (g["sigma"] * math.sqrt(2 * math.pi)) for v in fine], "b-", lw=1,
                label="Gaussian, KS D = %.3f" % g["ks_distance"])
        ax.plot(fine, [math.exp(-(v - x["x0"]) / x["mean_excess"]) / x["mean_excess"]
                       for v in fine], "r--", lw=1,
                label="exponential, KS D = %.3f" % x["ks_distance"])
        ax.set_yscale("log")
        shown = [v for v in p["density"] if v > 0]
        ax.set_ylim(min(shown) / 3.0, max(shown) * 3.0)
        ax.set_xlabel("top wall P*_zz = P_zz / (rho sigma^2 gamma_dot^2)")
        ax.set_ylabel("probability density (per unit P*)")
        ax.set_title(run_label(r), fontsize=7)
        ax.legend(fontsize=6)
    fig.suptitle("Figs. 16-18: PDF of the wall stress with maximum-likelihood fits")
    save(fig, "fig18_wall_stress_pdf.png")


def bounded_stress_cwt(bounded, save):
    """Fig. 19: Morlet modulus of the top wall's P*_zz, period against time, cone of influence."""
    runs = runs_with(bounded, "wall_stress_cwt")
    if not runs:
        return
    fig, axes = panel_grid(len(runs), 4.6, 3.6)
    for ax, (key, r) in zip(axes, runs):
        w = r["arrays"]["wall_stress_cwt"]
        m = ax.pcolormesh(w["times"], w["periods"], w["modulus"], shading="nearest", cmap="viridis")
        ax.plot(w["times"], w["coi_period"], "w--", lw=0.8)
        ax.plot(w["times"], w["ridge_period"], "r.", ms=0.8)
        ax.set_yscale("log")
        ax.set_ylim(w["periods"][0], w["periods"][-1])
        ax.set_xlabel("t*")
        ax.set_ylabel("Fourier period (t*)")
        ax.set_title(run_label(r), fontsize=7)
        fig.colorbar(m, ax=ax, label="|C(a, b)|")
    fig.suptitle("Fig. 19: Morlet modulus of the top wall's P*_zz (dashed: cone of influence, "
                 "red: ridge)")
    save(fig, "fig19_wall_stress_cwt.png")


def contact_force_figure(out, save):
    """Fig. 8: F(t) of a binary collision with the linear and the nonlinear (Hertz) laws."""
    cc = load(os.path.join(out, "contact_curves.json"), None)
    if not cc:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for law, style, name in (("linear", "-", "linear (Kelvin)"), ("hertz", "--", "nonlinear (Hertz, G_n(V))")):
        c = cc[law]
        ax.plot([1e3 * t for t in c["t"]], c["fn"], style, lw=1.2,
                label="%s: t_c = %.3g ms, peak %.3g N, e = %.3f" % (
                    name, 1e3 * c["contact_time"], c["peak_force"], c["restitution"]))
    ratio = cc["hertz"]["peak_force"] / cc["linear"]["peak_force"]
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("normal force F_n (N)")
    ax.set_title("Fig. 8: 4.8 mm glass beads at 0.56 m/s; peak ratio %.1f (paper: ~10)" % ratio,
                 fontsize=9)
    ax.legend(fontsize=7)
    save(fig, "fig08_contact_force.png")


def cluster_figure(runs, save):
    """Fig. 9: contact-cluster size PDFs and mean chain-likeness of the DEM runs."""
    rs = runs_with(runs, "clusters")
    if not rs:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for n, (key, r) in enumerate(rs):
        c = r["arrays"]["clusters"]
        counts = c["size_count"]
        total = sum(counts[1:])
        if not total:
            continue
        sizes = [s for s in range(1, len(counts)) if counts[s] > 0]
        label = "%s (%d samples)" % (r.get("scene_info", {}).get("tangential", key), c["samples"])
        axes[0].loglog(sizes, [counts[s] / total for s in sizes], "o-", ms=3, lw=0.8,
                       color="C%d" % n, label=label)
        k2 = c["mean_kappa2"]
        big = [s for s in sizes if s >= 3 and s < len(k2)]
        axes[1].semilogx(big, [k2[s] for s in big], "o-", ms=3, lw=0.8, color="C%d" % n, label=label)
    axes[0].set_xlabel("cluster size s (beads in contact)")
    axes[0].set_ylabel("P(s), clusters per cluster")
    axes[1].set_xlabel("cluster size s")
    axes[1].set_ylabel("mean kappa2 (1 chain, 1/4 flat, 0 compact)")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle("Fig. 9: contact clusters in the dense sheared DEM packing")
    save(fig, "fig09_clusters.png")


def bounded_gravity_bed(bounded, save):
    """Fig. 20 a, b: the runs under gravity. V_x over the top wall's (or its motor's) speed, the
    solid fraction (the paper's inset, here a panel of its own so that it hides no data) and T*
    against the height above the bottom wall plane in cm, with the bed's edge that
    `bed_thickness` reports and the paper's 3.2 cm."""
    runs = [(k, r) for k, r in sorted(bounded.items())
            if r.get("scene_info", {}).get("shear_over_gravity") and r.get("arrays", {}).get("profile")]
    if not runs:
        return
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    for n, (key, r) in enumerate(runs):
        p, info = r["arrays"]["profile"], r["scene_info"]
        cm = 100.0 * info["diameter_m"]
        h = [(z + 0.5 * p["lz"]) * cm for z in p["z"]]
        vx = nan_none(p["velocity_x"]["mean"])
        # The walls' speeds (the motor's for a loaded wall), in the profile's units.
        walls = r.get("summary", {}).get("walls", {})
        v0 = walls.get("bottom", {}).get("velocity_star", 0.0)
        vtop = walls.get("top", {}).get("velocity_star", v0 + p["lz"]) - v0
        lab = "%s, %s, N = %d" % (info["engine"], info.get("tangential", "smooth"), info["n_particles"])
        c = "C%d" % n
        axes[0].errorbar(h, [(v - v0) / vtop if v is not None else None for v in vx],
                         yerr=[e / vtop if e is not None else None
                               for e in nan_none(p["velocity_x"]["error"])],
                         fmt="o-", ms=3, lw=0.8, color=c, label=lab)
        axes[1].errorbar(h, nan_none(p["solid_fraction"]["mean"]),
                         yerr=nan_none(p["solid_fraction"]["error"]), fmt="o-", ms=3, lw=0.8,
                         color=c, label=lab)
        axes[2].errorbar(h, nan_none(p["T"]["mean"]), yerr=nan_none(p["T"]["error"]), fmt="o-",
                         ms=3, lw=0.8, color=c, label=lab)
        bed, _ = val(r["measurements"].get("bed_thickness"))
        if bed is not None and math.isfinite(bed):
            for ax in axes:
                ax.axvline(bed * cm, color=c, lw=0.6, ls="--")
    for ax in axes:
        ax.axvline(3.2, color="k", lw=0.8, ls=":", label="paper: bed 3.2 cm")
        ax.set_xlabel("height above the bottom wall plane (cm; dashed: the bed's edge)")
    axes[0].set_ylabel("<v_x> / V_top (top wall or motor)")
    axes[1].set_ylabel("solid fraction (grains)")
    axes[2].set_ylabel("T*")
    axes[2].set_yscale("log")
    axes[0].legend(fontsize=6, loc="upper left")
    axes[1].legend(fontsize=6, loc="lower left")
    axes[2].legend(fontsize=6, loc="lower right")
    fig.suptitle("Fig. 20 a, b: the ordered bed under gravity and the layers flowing over it")
    save(fig, "fig20_gravity_bed.png")


def bounded_figures(bounded, save):
    """The Sec. IV figures of the runs between walls."""
    for draw in (bounded_profiles, bounded_gravity_bed, bounded_light_profiles, bounded_structure,
                 bounded_wall_signal, bounded_stick_slip, bounded_projections, bounded_stress_pdf,
                 bounded_stress_cwt):
        draw(bounded, save)


def main(out):
    cases_list = load(os.path.join(out, "report_cases.json"), [])
    curves = load(os.path.join(out, "theory_curves.json"), {}).get("curves", {})
    cases = {}
    for c in cases_list:
        j = load(os.path.join(out, "cases", c["name"] + ".json"))
        if j:
            cases[c["name"]] = j
    runs = {}
    for c in cases_list:
        key = c.get("run")
        if key and key not in runs:
            r = load(os.path.join(out, "runs", key + ".json"))
            if r and "measurements" in r:
                runs[key] = r
    if not runs:
        print("make_figures: no run records in", out)
        return 0
    made = []
    # Runs between walls get their own figures (Sec. IV); the Sec. III figures take the rest.
    bounded = {k: r for k, r in runs.items() if r.get("scene_info", {}).get("bounded")}
    runs = {k: r for k, r in runs.items() if k not in bounded}

    def save(fig, name):
        readable_log_axes(fig)
        # Room for the figure title above the panels' own titles.
        fig.tight_layout(rect=(0, 0, 1, 0.97) if fig._suptitle is not None else None)
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)
        made.append(name)

    contact_force_figure(out, save)  # Fig. 8 (the contact laws), in every report
    cluster_figure(runs, save)  # Fig. 9 (DEM runs)
    # The unbounded DEM runs (Fig. 9) take no part in the hard-sphere figures of Sec. III.
    runs = {k: r for k, r in runs.items() if r.get("scene_info", {}).get("engine") != "dem"}
    if not runs:  # no hard-sphere runs: no Sec. III figures of theory curves without runs
        bounded_figures(bounded, save)
        print("make_figures: wrote", ", ".join(made))
        return 0

    def by_series(filter_fn=lambda r: True):
        groups = {}
        for key, r in runs.items():
            info = r.get("scene_info", {})
            if not filter_fn(r):
                continue
            label, marker, colour = series_of(info)
            groups.setdefault((label, marker, colour), []).append(r)
        for g in groups.values():
            g.sort(key=lambda r: r["scene_info"]["solid_fraction"])
        return groups

    def sheared_at_2(r):
        # Fig. 2b and Fig. 3 are at gamma_dot = 2 1/s (V0* = 52.08 for sigma = 4.8 mm); runs at
        # other shear rates (Fig. 6) go to their own figures.
        info = r["scene_info"]
        return info.get("restitution") != "impact_velocity" or abs(info.get("V0_star", 0) - 52.083) < 0.1

    # ---- Fig. 2b: T* against phi ----------------------------------------------------------
    fig, ax = plt.subplots(figsize=(7, 5))
    for (label, marker, colour), rs in by_series(sheared_at_2).items():
        phi = [r["scene_info"]["solid_fraction"] for r in rs]
        t = [val(r["measurements"].get("T_star"))[0] for r in rs]
        e = [val(r["measurements"].get("T_star"))[1] or 0 for r in rs]
        ax.errorbar(phi, nan_none(t), yerr=e, fmt=marker, color=colour, label=label, ms=6, capsize=2,
                    mfc="none" if "rough" in label else colour)
    for key, c in curves.items():
        if c.get("velocity_dependent") and abs(c.get("V0_star", 0) - 52.083) > 0.1:
            continue
        col = law_colour(key, curves)
        lbl = ("e0 = %g" % c["e0"]) if c.get("velocity_dependent") else ("const e = %g" % c["e0"])
        ax.plot(c["phi"], c["T_gauss_cs_eff"], "-", color=col, lw=1.2,
                label="Gaussian closure, CS g0, e_eff (%s)" % lbl)
        if c.get("velocity_dependent"):
            ax.plot(c["phi"], c["T_lsjc_gc_e0"], "--", color=col, lw=1.0,
                    label="paper's curve: LSJC/Eq. 15, g_c, e = e0 (%s)" % lbl)
    ax.set_yscale("log")
    ax.set_xlabel("solid fraction phi")
    ax.set_ylabel("T* = T/(sigma gamma_dot)^2")
    ax.set_title("Fig. 2b: granular temperature in unbounded simple shear")
    ax.legend(fontsize=6.5, loc="upper right")
    save(fig, "fig2b_temperature.png")

    # ---- Fig. 2c / 2e: profiles -------------------------------------------------------------
    for rough, name, title in ((False, "fig2c_profiles_smooth.png", "Fig. 2c: smooth spheres"),
                               (True, "fig2e_profiles_rough.png", "Fig. 2e: rough spheres")):
        sel = [r for r in runs.values() if bool(r["scene_info"].get("rough")) == rough
               and r["scene_info"]["solid_fraction"] <= 0.46 and "profile" in r.get("arrays", {})]
        if not sel:
            continue
        sel.sort(key=lambda r: (series_of(r["scene_info"])[0], r["scene_info"]["solid_fraction"]))
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        for r in sel:
            p = r["arrays"]["profile"]
            lz = p["lz"]
            z = [x / lz for x in p["z"]]
            label, marker, colour = series_of(r["scene_info"])
            lab = "%s, phi = %g" % (label, r["scene_info"]["solid_fraction"])
            axes[0].errorbar(z, p["T_x"]["mean"], yerr=p["T_x"]["error"], fmt=marker + "-", ms=4,
                             label="T_x*: " + lab, lw=0.8)
            axes[0].errorbar(z, p["T_z"]["mean"], yerr=p["T_z"]["error"], fmt=marker + ":", ms=4,
                             mfc="none", label="T_z*: " + lab, lw=0.8)
            axes[1].errorbar(z, [v / lz for v in nan_none(p["velocity_x"]["mean"])],
                             yerr=[e / lz for e in nan_none(p["velocity_x"]["error"])],
                             fmt=marker, ms=4, label=lab)
        axes[1].plot([-0.5, 0.5], [-0.5, 0.5], "k-", lw=0.8, label="u_x = gamma_dot z")
        axes[0].set_yscale("log")
        axes[0].set_xlabel("z / L_z")
        axes[0].set_ylabel("T_x*, T_z*")
        axes[1].set_xlabel("z / L_z")
        axes[1].set_ylabel("<v_x> / (gamma_dot L_z)")
        axes[0].legend(fontsize=6)
        axes[1].legend(fontsize=6)
        fig.suptitle(title + ": layer profiles (flat in unbounded shear)")
        save(fig, name)

    # ---- Fig. 2d / 2f: PDFs in ln(-ln p/p0) form --------------------------------------------
    def closest(filter_fn, phi):
        sel = [r for r in runs.values() if filter_fn(r["scene_info"])]
        if not sel:
            return None
        return min(sel, key=lambda r: abs(r["scene_info"]["solid_fraction"] - phi))

    r = closest(lambda i: not i.get("rough") and i.get("restitution") == "impact_velocity"
                and abs(i["e0"] - 0.93) < 1e-9, 0.4)
    if r and "pdf" in r.get("arrays", {}):
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        for comp, marker in (("c_x", "^"), ("c_y", "s"), ("c_z", "v")):
            e = r["arrays"]["pdf"].get(comp, {})
            axes[0].semilogy(e.get("centres", []), e.get("density", []), marker, ms=3, label=comp)
            st = e.get("stretched")
            if st:
                axes[1].plot(st["ln_abs_v"], st["y"], marker, ms=3,
                             label="%s: slope %.2f" % (comp, e.get("slope", float("nan"))))
        xs = [-2.0, 2.0]
        axes[1].plot(xs, [2 * x for x in xs], "k-", lw=0.8, label="slope 2 (Gaussian)")
        axes[0].set_xlabel("peculiar velocity v* = c / (sigma gamma_dot)")
        axes[0].set_ylabel("probability density p(v*)")
        axes[1].set_xlabel("ln |v*|")
        axes[1].set_ylabel("ln(-ln p/p0)")
        axes[1].set_xlim(-3, 2.5)
        axes[0].legend(fontsize=7)
        axes[1].legend(fontsize=7)
        fig.suptitle("Fig. 2d: velocity PDFs, smooth e0 = 0.93, phi = %g" % r["scene_info"]["solid_fraction"])
        save(fig, "fig2d_velocity_pdf.png")

    r = closest(lambda i: i.get("rough") and abs(i["e0"] - 0.93) < 1e-9, 0.4)
    if r and "omega_y" in r.get("arrays", {}).get("pdf", {}):
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        for comp, marker in (("omega_x", "^"), ("omega_y", "s"), ("omega_z", "v")):
            e = r["arrays"]["pdf"].get(comp, {})
            axes[0].semilogy(e.get("centres", []), e.get("density", []), marker, ms=3, label=comp)
            st = e.get("stretched")
            if st:
                axes[1].plot(st["ln_abs_v"], st["y"], marker, ms=3, label=comp)
        xs = [-2.0, 2.0]
        axes[1].plot(xs, [2 * x for x in xs], "k-", lw=0.8, label="slope 2 (Gaussian)")
        axes[0].set_xlabel("spin - layer mean spin (units of gamma_dot)")
        axes[0].set_ylabel("probability density p(omega*)")
        axes[1].set_xlabel("ln |omega*|")
        axes[1].set_ylabel("ln(-ln p/p0)")
        axes[1].set_xlim(-3, 2.5)
        axes[0].legend(fontsize=7)
        axes[1].legend(fontsize=7)
        om = val(r["measurements"].get("omega_y_star"))[0]
        fig.suptitle("Fig. 2f: spin PDFs, rough steel, phi = %g (mean omega_y* = %s)"
                     % (r["scene_info"]["solid_fraction"], "%.3f" % om if om is not None else "n/a"))
        save(fig, "fig2f_spin_pdf.png")

    # ---- Fig. 3: Q6 sqrt(N_b) ---------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for (label, marker, colour), rs in by_series().items():
        phi = [r["scene_info"]["solid_fraction"] for r in rs]
        q = [val(r["measurements"].get("Q6_sqrtNb"))[0] for r in rs]
        e = [val(r["measurements"].get("Q6_sqrtNb"))[1] or 0 for r in rs]
        ax.errorbar(phi, nan_none(q), yerr=e, fmt=marker, color=colour, label=label, capsize=2)
    ax.axhline(0.981, color="k", lw=0.8, ls=":", label="uncorrelated bonds (0.981)")
    ax.axhspan(1.0, 2.5, color="0.9", label="paper: ~1 to ~2.5 (Fig. 3)")
    ax.set_xlabel("solid fraction phi")
    ax.set_ylabel("Q6 sqrt(N_b)  (bonds < 1.2 sigma)")
    ax.set_title("Fig. 3: bond-orientational order")
    ax.legend(fontsize=7)
    save(fig, "fig3_q6.png")

    # ---- Fig. 4: mixing ------------------------------------------------------------------
    mix = [(n, c) for n, c in cases.items() if c.get("observable") == "mixing_D_star"]
    if mix:
        fig, axes = plt.subplots(1, len(mix) + 1, figsize=(5 * (len(mix) + 1), 4.2), squeeze=False)
        axes = axes[0]
        for k, (name, c) in enumerate(mix):
            r = runs.get(c.get("run"))
            if not r:
                continue
            m = r["arrays"]["mixing"]
            lz = m["lz"]
            sig = 1.0 / lz
            d_msd = val(r["measurements"].get("D_star_z"))[0]
            t_eq = m["t_eq"]
            a1_eq = None
            for t, a in zip(m["t"], m["a1"]):
                if t >= t_eq:
                    a1_eq = a
                    break
            lam = 4 * math.pi ** 2 * sig ** 2 * d_msd if d_msd else None
            t_shift = None
            if lam and a1_eq and a1_eq > 0:
                t_shift = t_eq - math.log((2 / math.pi) / a1_eq) / lam
            ax = axes[k]
            zs = [z / lz for z in m["z"]]
            for snap in m["profiles"]:
                if snap["t"] < t_eq:
                    continue
                line = ax.plot(zs, snap["fraction"], "o", ms=3, label="t* = %.0f" % snap["t"])[0]
                if t_shift is not None:
                    te = snap["t"] - t_shift
                    zf = [-0.5 + i / 200 for i in range(201)]
                    y = [0.5 + sum(2 / (n * math.pi) * math.sin(2 * n * math.pi * z)
                                   * math.exp(-4 * math.pi ** 2 * n * n * sig ** 2 * d_msd * te)
                                   for n in range(1, 400, 2)) for z in zf]
                    ax.plot(zf, y, "-", color=line.get_color(), lw=0.8)
            info = r["scene_info"]
            ax.set_title("phi = %g, N = %d, sigma* = %.3f" % (info["solid_fraction"], info["n_particles"], sig),
                         fontsize=9)
            ax.set_xlabel("z / L_z")
            ax.set_ylabel("light fraction Phi*")
            ax.legend(fontsize=6)
            axa = axes[-1]
            axa.semilogy(m["t"], [max(a, 1e-4) for a in m["a1"]], "-", lw=0.8,
                         label="A1, phi = %g" % info["solid_fraction"])
            fit = m.get("fit", {})
            if fit:
                ts = [fit["t_lo"], fit["t_hi"]]
                axa.semilogy(ts, [math.exp(fit["intercept"] - fit["rate"] * t) for t in ts], "k--", lw=0.8,
                             label="fit: D* = %.3f (Einstein %.3f)" % (fit["D"], d_msd or float("nan")))
            axa.axhline(3 * m["noise"], color="0.6", lw=0.6, ls=":")
            axa.set_xlabel("t*")
            axa.set_ylabel("A1 = 2 int Phi* sin(2 pi z*) dz*")
            axa.legend(fontsize=6)
        fig.suptitle("Fig. 4: mixing of the light half; lines: Fickian series (Eq. 18) with the Einstein "
                     "D_z* of the run, time origin matched at the start of production", fontsize=9)
        save(fig, "fig4_mixing.png")

    # ---- Fig. 5b / 6a: MSD ---------------------------------------------------------------
    dense = sorted([r for r in runs.values() if r["scene_info"]["solid_fraction"] >= 0.5
                    and "msd" in r.get("arrays", {})], key=lambda r: r["scene_info"]["solid_fraction"])
    if dense:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for r in dense:
            msd = r["arrays"]["msd"]
            label, marker, colour = series_of(r["scene_info"])
            d, _ = val(r["measurements"].get("D_star_z"))
            shear = 2.0 if abs(r["scene_info"].get("V0_star", 52.083) - 52.083) < 0.1 else 4.0
            ax.plot(msd["lag_time"], msd["z"]["mean"], marker, ms=3, color=colour, mfc="none",
                    label="%s, phi = %g, gamma_dot = %g 1/s: D_z* = %s" % (
                        label, r["scene_info"]["solid_fraction"], shear, "%.4f" % d if d else "n/a"))
            fit = msd.get("fit", {})
            if fit.get("found"):
                ts = [0, msd["lag_time"][-1]]
                ax.plot(ts, [2 * fit["D"] * t + fit["intercept"] for t in ts], "-", color=colour, lw=0.8)
        ax.set_xlabel("delay time tau*")
        ax.set_ylabel("<dz*^2>")
        ax.set_title("Fig. 5b / 6a: mean-square displacement along the gradient")
        ax.legend(fontsize=6)
        save(fig, "fig5b_msd.png")

    # ---- Fig. 5c / 6b: D_z* against phi ---------------------------------------------------
    fig, ax = plt.subplots(figsize=(7, 5))
    for (label, marker, colour), rs in by_series(sheared_at_2).items():
        phi = [r["scene_info"]["solid_fraction"] for r in rs]
        d = [val(r["measurements"].get("D_star_z"))[0] for r in rs]
        e = [val(r["measurements"].get("D_star_z"))[1] or 0 for r in rs]
        ax.errorbar(phi, nan_none(d), yerr=e, fmt=marker, color=colour, label=label, capsize=2,
                    mfc="none" if "rough" in label else colour)
    for key, c in curves.items():
        if not c.get("velocity_dependent") or abs(c.get("V0_star", 0) - 52.083) > 0.1:
            continue
        col = law_colour(key, curves)
        ax.plot(c["phi"], c["Dz_seed_gc_gauss"], "--", color=col, lw=1.0,
                label="paper's D* formula, g_c, T_z* of the Gaussian closure (e0 = %g)" % c["e0"])
        ax.plot(c["phi"], c["Dz_grad_cs_gauss"], "-", color=col, lw=1.0,
                label="Enskog/Grad D_zz, CS g0, Gaussian closure (e0 = %g)" % c["e0"])
    # The paper's numbers (Sec. III text, SPEC 5).
    ax.plot([0.56], [0.059], "*", color="tab:blue", ms=12, mec="k", label="paper: 0.059 (e0 = 0.93, phi = 0.56)")
    ax.plot([0.565], [0.05], "*", color="tab:red", ms=12, mec="k", label="paper: 0.05 (e0 = 0.84, phi = 0.565)")
    ax.plot([0.565], [0.0394], "*", color="tab:purple", ms=12, mec="k",
            label="paper: 0.0394 (rough glass, 4 1/s)")
    for r in runs.values():
        info = r["scene_info"]
        if info.get("rough") and abs(info.get("V0_star", 52.083) - 52.083) > 0.1:
            d, e = val(r["measurements"].get("D_star_z"))
            ax.errorbar([info["solid_fraction"]], [d], yerr=[e or 0], fmt="v", color="k", mfc="none",
                        label="rough glass, gamma_dot = 4 1/s")
    ax.set_yscale("log")
    ax.set_xlabel("solid fraction phi")
    ax.set_ylabel("D_z* = D_z/(sigma^2 gamma_dot)")
    ax.set_title("Fig. 5c / 6b: gradient self-diffusion")
    ax.legend(fontsize=6)
    save(fig, "fig5c_diffusion.png")

    # ---- Fig. 7: free times --------------------------------------------------------------
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    shown = 0
    for r in sorted(runs.values(), key=lambda r: r["scene_info"]["solid_fraction"]):
        info = r["scene_info"]
        ft = r.get("arrays", {}).get("free_time")
        if not ft or not (info["solid_fraction"] <= 0.21 or info["solid_fraction"] >= 0.55):
            continue
        label, marker, colour = series_of(info)
        pdf = ft["pdf"]
        axes[0].loglog(pdf["centres"], pdf["density"], marker + "-", ms=3, lw=0.6, color=colour,
                       mfc="none" if info["solid_fraction"] < 0.3 else colour,
                       label="%s, phi = %g" % (label, info["solid_fraction"]))
        shown += 1
    if shown:
        xs = [1e-3, 1e-1]
        axes[0].loglog(xs, [1e-4 * (x / 1e-1) ** -3 for x in xs], "k-", lw=1, label="tau^-3")
        axes[0].set_xlabel("free time tau* = gamma_dot tau")
        axes[0].set_ylabel("P(tau*)")
        axes[0].set_ylim(1e-6, None)
        axes[0].legend(fontsize=6)
    for (label, marker, colour), rs in by_series(sheared_at_2).items():
        phi = [r["scene_info"]["solid_fraction"] for r in rs]
        m = [val(r["measurements"].get("mean_free_time_star"))[0] for r in rs]
        axes[1].semilogy(phi, m, marker, color=colour, label=label, mfc="none" if "rough" in label else colour)
    for key, c in curves.items():
        if c.get("velocity_dependent") and abs(c.get("V0_star", 0) - 52.083) > 0.1:
            continue
        col = law_colour(key, curves)
        axes[1].semilogy(c["phi"], c["mft_enskog_cs_gauss"], "-", color=col, lw=1,
                         label="Enskog 1/omega_E, CS g0, Gaussian-closure T* (%s)" % key.split(" V0")[0])
    axes[1].set_xlabel("solid fraction phi")
    axes[1].set_ylabel("mean free time tau_f*")
    axes[1].legend(fontsize=6)
    fig.suptitle("Fig. 7: free times (a) PDFs, (b) mean free time")
    save(fig, "fig7_free_times.png")

    bounded_figures(bounded, save)
    print("make_figures: wrote", ", ".join(made))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
