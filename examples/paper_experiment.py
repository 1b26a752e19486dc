#!/usr/bin/env python3
"""The chapter's experiment from the FMU: its Figures 9, 10 and 11, an animation of one cycle,
and the table of figures, for the chapter's three films.

The FMU (target/fmu/LaminatedFin.fmu) runs in an fmpy Co-Simulation loop at 1 ms with the
chapter's PD servo computed at every communication point (lamfin_sweep.cosim.servo_run, the
loop the design sweeps use). Writes, into --out (out/paper):

  fig10_tracking.png   desired and actual fin angle against time, and below them the tracking
                       error (actual - desired), for each film
  fig11_torque.png     actuator torque against time, with the limits
  fig9_film.png        the film outline (lines) and the fin (bars) at eight instants of the
                       last cycle, coloured by time (colour bar; a legend tells them apart)
  cycle.gif            the softest film through the last cycle
  figures.csv          amplitude, tracking error, saturation, peak contact force, I_F range

The amplitude, tracking error and saturation are taken over t >= 0.5 s (the motion is periodic
from the second cycle), the peak contact force and the I_F range over the whole run: the same
windows as `lamfin run --all-films`, whose table this one reproduces.
"""

import argparse
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from lamfin_sweep.cosim import servo_run  # noqa: E402
from lamfin_sweep.fmu import FmuFile, unpack  # noqa: E402

FILMS_GFCM2 = [3.14, 31.4, 314.0]
JOINTS = 41  # the default FMU's film: R1..R21, then L1..L20
FIN_LENGTH, HALF_THICKNESS = 0.08, 0.001  # the FMU's defaults [m]
WINDOW_START = 0.5  # s
COLUMNS = [
    ("EI_gfcm2", "gf.cm2"),
    ("amplitude_max_deg", "deg"),
    ("amplitude_min_deg", "deg"),
    ("rms_tracking_error_deg", "deg"),
    ("saturation_fraction", "1"),
    ("peak_contact_force", "N"),
    ("I_F_min", "kg.m2"),
    ("I_F_max", "kg.m2"),
]


def sci(value, digits=4):
    """A number in scientific notation as Rust's `{:.4e}` prints it (the library's table):
    `digits` decimals, then the exponent without "+" or leading zeros, e.g. 5.9142e-4."""
    if not math.isfinite(value):
        return "NaN" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    mantissa, exponent = f"{value:.{digits}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def run_film(unpacked, ei_gfcm2, t_end, step):
    """The servo run of one film, with the outputs the figures need."""
    record = ["tau_applied", "tau_p", "I_F"]
    record += [f"f_contact[{i}]" for i in range(1, JOINTS + 1)]
    record += [f"x_joint[{i}]" for i in range(1, JOINTS + 1)]
    record += [f"y_joint[{i}]" for i in range(1, JOINTS + 1)]
    s = servo_run(unpacked, {"EI_gfcm2": ei_gfcm2}, t_end, step, record, f"film {ei_gfcm2}")
    s["f_contact"] = np.column_stack([s.pop(f"f_contact[{i}]") for i in range(1, JOINTS + 1)])
    s["x"] = np.column_stack([s.pop(f"x_joint[{i}]") for i in range(1, JOINTS + 1)])
    s["y"] = np.column_stack([s.pop(f"y_joint[{i}]") for i in range(1, JOINTS + 1)])
    return s


def figures(ei_gfcm2, s):
    """The table's row of one film (windows as in `lamfin run`)."""
    w = s["t"] >= WINDOW_START - 1e-12
    dev = s["theta"][w] - math.pi / 2
    return {
        "EI_gfcm2": ei_gfcm2,
        "amplitude_max_deg": math.degrees(float(dev.max())),
        "amplitude_min_deg": math.degrees(float(dev.min())),
        "rms_tracking_error_deg": math.degrees(math.sqrt(float(np.mean((s["theta_d"][w] - s["theta"][w]) ** 2)))),
        "saturation_fraction": float(np.mean(s["saturated"][w])),
        "peak_contact_force": float(s["f_contact"].max()),
        "I_F_min": float(s["I_F"].min()),
        "I_F_max": float(s["I_F"].max()),
    }


def outline(s, k):
    """The film's outline at sample k: R1 .. R21 (apex), then L20 .. L1 (open at the base)."""
    order = list(range(21)) + list(range(JOINTS - 1, 20, -1))
    return s["x"][k, order], s["y"][k, order]


def fin(theta):
    """The fin plate's corners (pivot to tip, thickness 2h)."""
    e = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-e[1], e[0]])
    tip = FIN_LENGTH * e
    pts = [HALF_THICKNESS * n, tip + HALF_THICKNESS * n, tip - HALF_THICKNESS * n, -HALF_THICKNESS * n]
    return np.array(pts)


def last_cycle(s, frequency=2.0):
    """Sample indices of the last whole cycle."""
    t = s["t"]
    period = 1.0 / frequency
    start = math.floor(t[-1] / period + 1e-9) - 1
    return np.nonzero((t >= start * period - 1e-12) & (t <= (start + 1) * period + 1e-12))[0]


X_LABEL = "x, across the fin at rest [mm]"
Y_LABEL = "y, along the fin at rest [mm]"


def film_title(ei):
    return f"film flexural rigidity EI = {ei:g} gf cm²"


def plot_tracking(runs, path):
    """Per film, the desired and the actual fin angle, and below it the tracking error."""
    fig, axes = plt.subplots(2 * len(runs), 1, figsize=(8, 3.4 * len(runs)), sharex=True, layout="constrained",
                             gridspec_kw={"height_ratios": [2, 1] * len(runs)})
    for (ei, s), ax, ax_err in zip(runs, axes[0::2], axes[1::2]):
        rms = figures(ei, s)["rms_tracking_error_deg"]
        ax.plot(s["t"], np.degrees(s["theta_d"]), "--", color="0.4", label=r"desired angle $\theta_\mathrm{d}$")
        ax.plot(s["t"], np.degrees(s["theta"]), color="C0", label=r"actual angle $\theta$")
        ax.set_ylabel("fin angle [deg]")
        ax.set_title(f"{film_title(ei)}: RMS tracking error {rms:.3f} deg over t ≥ {WINDOW_START:g} s", fontsize=10)
        ax.grid(alpha=0.3)
        ax_err.axhline(0.0, color="0.4", lw=0.8, ls="--")
        ax_err.plot(s["t"], np.degrees(s["theta"] - s["theta_d"]), color="C3", lw=1,
                    label=r"tracking error $\theta - \theta_\mathrm{d}$ (actual $-$ desired)")
        ax_err.set_ylabel("error [deg]")
        ax_err.grid(alpha=0.3)
    for ax in axes:
        ax.ticklabel_format(useOffset=False)
    axes[-1].set_xlabel("time t [s]")
    handles = axes[0].get_legend_handles_labels()[0] + axes[1].get_legend_handles_labels()[0]
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center", ncols=3, fontsize=9)
    fig.suptitle("Fig. 10: tracking of the desired fin angle (PD servo, 1 ms)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_torque(runs, tau_max, path):
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.4 * len(runs) + 0.4), sharex=True, layout="constrained")
    for ax, (ei, s) in zip(axes, runs):
        ax.plot(s["t"], s["tau_A"], color="C3", lw=0.8, label=r"actuator torque $\tau_\mathrm{A}$")
        for limit in (-tau_max, tau_max):
            ax.axhline(limit, color="0.3", ls=":", lw=1, label=f"torque limits ±{tau_max:g} N m")
        ax.set_ylabel(r"torque $\tau_\mathrm{A}$ [N m]")
        ax.set_title(film_title(ei), fontsize=10)
        ax.grid(alpha=0.3)
        ax.ticklabel_format(useOffset=False)
    axes[-1].set_xlabel("time t [s]")
    handles = axes[0].get_legend_handles_labels()[0][:2]
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center", ncols=2, fontsize=9)
    fig.suptitle("Fig. 11: actuator torque")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_film(runs, path):
    """Per film, the film's outline (lines) and the fin (bars) at eight instants of the last
    cycle, 1/8 cycle apart, coloured by time (the colour bar)."""
    fig, axes = plt.subplots(1, len(runs), figsize=(3.5 * len(runs) + 1.5, 6), sharey=True, layout="constrained")
    t = runs[0][1]["t"]
    cycle = last_cycle(runs[0][1])
    picks = cycle[np.linspace(0, len(cycle) - 1, 8, endpoint=False).astype(int)]
    colors = plt.cm.viridis(np.linspace(0, 1, len(picks)))
    for ax, (ei, s) in zip(axes, runs):
        assert np.array_equal(s["t"], t), "the films share their sampling times"
        for k, c in zip(picks, colors):
            x, y = outline(s, k)
            ax.plot(x * 1e3, y * 1e3, color=c, lw=1)
            ax.fill(*(fin(s["theta"][k]) * 1e3).T, color=c, alpha=0.6)
        ax.set_aspect("equal")
        ax.set_xlim(-25, 25)
        ax.set_xlabel(X_LABEL)
        ax.set_title(film_title(ei), fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(Y_LABEL)
    key = [Line2D([], [], color="0.3", lw=1, label="film outline (line)"),
           Patch(color="0.3", alpha=0.6, label="fin plate (bar), pivot at the origin")]
    fig.legend(handles=key, loc="outside lower center", ncols=2, fontsize=9,
               title="colour: the instant's time (colour bar)", title_fontsize=9)
    # A discrete colour bar: one band per instant, labelled with its time.
    times = t[picks]
    eighth = (t[cycle[-1]] - t[cycle[0]]) / 8
    half = 0.5 * eighth
    bounds = np.append(times - half, times[-1] + half)
    mappable = ScalarMappable(BoundaryNorm(bounds, len(picks)), ListedColormap(colors))
    bar = fig.colorbar(mappable, ax=axes, ticks=times, shrink=0.8, aspect=30)
    bar.ax.set_yticklabels([f"{v:.3f}" for v in times])
    bar.set_label(f"time t of the instant [s]; {1e3 * eighth:g} ms (1/8 cycle) apart")
    span = f"t = {t[cycle[0]]:.1f} to {t[cycle[-1]]:.1f} s"
    fig.suptitle(f"Fig. 9: film and fin at eight instants of the last cycle, {span}")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def animate(ei, s, path):
    cycle = last_cycle(s)[::10]
    fig, ax = plt.subplots(figsize=(3.2, 5))
    ax.set_aspect("equal")
    ax.set_xlim(-25, 25)
    ax.set_ylim(-5, 105)
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(Y_LABEL)
    (film_line,) = ax.plot([], [], color="C0", lw=1.5)
    (fin_patch,) = ax.fill([0], [0], color="C3", alpha=0.8)
    label = ax.text(0.03, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)

    def draw(k):
        x, y = outline(s, k)
        film_line.set_data(x * 1e3, y * 1e3)
        fin_patch.set_xy(fin(s["theta"][k]) * 1e3)
        label.set_text(f"EI = {ei:g} gf cm$^2$, t = {s['t'][k]:.2f} s")
        return film_line, fin_patch, label

    fig.tight_layout()
    FuncAnimation(fig, draw, frames=cycle, blit=False).save(path, writer=PillowWriter(fps=20))
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "LaminatedFin.fmu"))
    ap.add_argument("--t-end", type=float, default=3.0, help="duration [s] (3)")
    ap.add_argument("--out", default=str(ROOT / "out" / "paper"), help="output folder")
    args = ap.parse_args(argv)
    if args.t_end < 1.0:
        ap.error("--t-end must be at least 1 s (one cycle after the first)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    unpacked = unpack(FmuFile.read(args.fmu))
    tau_max = unpacked.variables.start("tau_max")
    runs = [(ei, run_film(unpacked, ei, args.t_end, 1e-3)) for ei in FILMS_GFCM2]
    rows = [figures(ei, s) for ei, s in runs]

    with open(out / "figures.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([c for c, _ in COLUMNS])
        w.writerow([u for _, u in COLUMNS])
        for r in rows:
            w.writerow([repr(r[c]) for c, _ in COLUMNS])
    plot_tracking(runs, out / "fig10_tracking.png")
    plot_torque(runs, tau_max, out / "fig11_torque.png")
    plot_film(runs, out / "fig9_film.png")
    animate(*runs[0], out / "cycle.gif")

    print(f"The chapter's experiment through the FMU: {args.t_end} s, servo and communication step 1 ms")
    print(f"amplitude, tracking, saturation over t >= {WINDOW_START} s; peak force and I_F over the run")
    print(f"{'EI':>7} {'max':>8} {'min':>8} {'RMS err':>8} {'sat':>6} {'peak f':>8} {'I_F min':>10} {'I_F max':>10}")
    print(f"{'gf.cm2':>7} {'deg':>8} {'deg':>8} {'deg':>8} {'%':>6} {'N':>8} {'kg.m2':>10} {'kg.m2':>10}")
    for r in rows:
        print(
            f"{r['EI_gfcm2']:>7g} {r['amplitude_max_deg']:>8.3f} {r['amplitude_min_deg']:>8.3f} "
            f"{r['rms_tracking_error_deg']:>8.4f} {100 * r['saturation_fraction']:>6.2f} "
            f"{r['peak_contact_force']:>8.4f} {sci(r['I_F_min']):>10} {sci(r['I_F_max']):>10}"
        )
    print("max, min: fin angle from rest (theta - 90 deg), extremes; RMS err: tracking error; "
          "sat: samples at the torque limit")
    print("peak f: largest contact force on one film joint; I_F: inertia of the fluid the film encloses, "
          "carried by the fin")
    print(f"wrote {out}/: fig9_film.png fig10_tracking.png fig11_torque.png cycle.gif figures.csv")


if __name__ == "__main__":
    main()
