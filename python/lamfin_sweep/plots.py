"""PNG plots of the figures across a sweep: for each swept parameter, the six figures against
it (one line per value of the other parameter of a two-parameter grid, points otherwise), and
for a two-parameter grid, heat maps of the six figures. Failed cases are left out (blank).

Every name on a plot (a swept parameter, a figure) is shown in words with its unit and in a
display unit chosen for the values (mN rather than 0.00xx N): QUANTITIES holds them all. No axis
uses matplotlib's offset or scientific notation, and an axis whose values spread over less than
NARROW of their size says so in its panel's title."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib import ticker  # noqa: E402

from .cosim import FIGURES  # noqa: E402

DEG = 180.0 / math.pi
GFCM2_PER_NM2 = 1.0 / 9.80665e-7  # 1 gf cm2 = 9.80665e-7 N m2

# name -> (words, display unit, display value per value in the table's unit). The table's
# units are the FMU's (SI; EI_gfcm2 in gf cm2) and those of cosim.FIGURES.
QUANTITIES = {
    # The figures (cosim.FIGURES).
    "mean_thrust": ("mean thrust", "mN", 1e3),
    "mean_power": ("mean actuator power", "mW", 1e3),
    "thrust_per_watt": ("thrust per watt", "N/W", 1.0),
    "peak_torque": ("peak |actuator torque|", "mN m", 1e3),
    "achieved_amplitude_deg": ("achieved fin amplitude", "deg", 1.0),
    "rms_error_deg": ("RMS tracking error", "deg", 1.0),
    # The swimming robot's figures (swim.FIGURES; mean_thrust and mean_power as above).
    "steady_speed": ("steady swimming speed", "mm/s", 1e3),
    "efficiency": ("propulsive efficiency mean(U T) / mean(P)", "%", 100.0),
    "cost_of_transport": ("cost of transport P / (M g U)", "–", 1.0),
    "t_steady": ("time to steady swimming (blank: not steady)", "s", 1.0),
    "strouhal": ("Strouhal number A f / U", "–", 1.0),
    # The hull's parameters (swim).
    "M": ("hull mass with its added mass", "kg", 1.0),
    "C_hull": ("hull drag coefficient", "–", 1.0),
    "A_hull": ("hull frontal area", "cm²", 1e4),
    "rho_w": ("water density", "kg/m³", 1.0),
    "U_start": ("initial swimming speed", "mm/s", 1e3),
    # The servo's settings.
    "K_P": ("servo proportional gain", "N m/rad", 1.0),
    "K_D": ("servo derivative gain", "N m s/rad", 1.0),
    "amplitude_deg": ("desired fin amplitude", "deg", 1.0),
    "frequency": ("stroke frequency", "Hz", 1.0),
    # The FMU's parameters.
    "EI_gfcm2": ("film flexural rigidity EI", "gf cm²", 1.0),
    "EI": ("film flexural rigidity EI", "gf cm²", GFCM2_PER_NM2),
    "inertia_fin": ("fin moment of inertia", "g cm²", 1e7),
    "fin_length": ("fin length", "mm", 1e3),
    "fin_half_thickness": ("fin half-thickness", "mm", 1e3),
    "base_half_width": ("film base half-width", "mm", 1e3),
    "link_length": ("film link length", "mm", 1e3),
    "depth": ("fin and film depth", "mm", 1e3),
    "joint_damping": ("film joint damping", "mN m s/rad", 1e3),
    "contact_stiffness": ("contact stiffness", "N/m", 1.0),
    "contact_damping": ("contact damping", "N s/m", 1.0),
    "fluid_density": ("enclosed fluid density", "kg/m³", 1.0),
    "water_density": ("water density", "kg/m³", 1.0),
    "drag_coefficient": ("drag coefficient of a film link", "–", 1.0),
    "k_A": ("added-mass factor of the outer water", "–", 1.0),
    "tau_max": ("actuator torque limit", "mN m", 1e3),
    "rest_r1": ("rest angle of joint R1", "deg", DEG),
    "rest_r17": ("rest angle of joint R17", "deg", DEG),
    "rest_r21": ("rest angle of joint R21", "deg", DEG),
    "rest_l1": ("rest angle of joint L1", "deg", DEG),
    "rest_l17": ("rest angle of joint L17", "deg", DEG),
    "theta_start": ("initial fin angle", "deg", DEG),
    "omega_start": ("initial fin rate", "deg/s", DEG),
    "closure_gain": ("loop-closure gain", "1/s", 1.0),
    "dt_internal": ("largest internal step", "ms", 1e3),
    "rtol": ("relative tolerance", "–", 1.0),
    "atol": ("absolute tolerance", "–", 1.0),
}

NARROW = 0.10  # an axis whose values spread over less than this fraction of their size says so


def quantity(name):
    """(words, unit, scale) of a name; a name not in QUANTITIES is shown as it is spelled."""
    return QUANTITIES.get(name, (name.replace("_", " "), "as in the FMU", 1.0))


def label(name):
    """An axis label: words [unit]."""
    words, unit, _ = quantity(name)
    return f"{words} [{unit}]"


def shown(name, value):
    """A value in its display unit."""
    return value * quantity(name)[2]


def value_text(name, value):
    """A value in its display unit, e.g. '70 mm' for a fin_length of 0.07."""
    unit = quantity(name)[1]
    return f"{shown(name, value):g}" + ("" if unit == "–" else f" {unit}")


def narrow_note(name, values, what="axis"):
    """'' or, if the values spread over less than NARROW of their size, a note that says so."""
    v = np.array([shown(name, x) for x in values if not math.isnan(x)])
    if len(v) < 2:
        return ""
    lo, hi = float(v.min()), float(v.max())
    size = max(abs(lo), abs(hi))
    if hi <= lo or lo * hi <= 0 or (hi - lo) >= NARROW * size:
        return ""
    unit = quantity(name)[1]
    digits = _digits(lo, hi)
    return (f"narrow {what}: all within {lo:.{digits}g}–{hi:.{digits}g} {unit} "
            f"(a spread of {100 * (hi - lo) / abs(np.mean(v)):.2g} % of the mean)")


def _plain(ax):
    """No offset ('+1e1') and no scientific factor ('1e-3') on either axis of ax."""
    for axis in (ax.xaxis, ax.yaxis):
        fmt = axis.get_major_formatter()
        if isinstance(fmt, ticker.ScalarFormatter):
            fmt.set_useOffset(False)
            fmt.set_scientific(False)


def _log_scale(values):
    v = [x for x in values if not math.isnan(x)]
    return bool(v) and min(v) > 0 and max(v) / min(v) >= 20


def _digits(lo, hi):
    """Significant digits that tell apart values spread over lo..hi (3 at least)."""
    big = max(abs(lo), abs(hi))
    if not hi > lo or big == 0:  # also when either is NaN
        return 3
    return max(3, math.ceil(math.log10(big / (hi - lo))) + 2)


def _panels(title, width=15):
    fig, axes = plt.subplots(2, 3, figsize=(width, 8.5), layout="constrained")
    fig.suptitle(title)
    return fig, axes.ravel()


def lines_figure(rows, x, group, title, figures=FIGURES):
    """The six figures against parameter x; one line per value of `group` (or None)."""
    fig, axes = _panels(title)
    groups = sorted({r[group] for r in rows}) if group else [None]
    log_x = _log_scale([r[x] for r in rows])
    for ax, figure in zip(axes, figures):
        for g in groups:
            sel = sorted((r for r in rows if group is None or r[group] == g), key=lambda r: r[x])
            xs = [shown(x, r[x]) for r in sel]
            ys = [shown(figure, r[figure]) for r in sel]
            style = "o-" if group or len(xs) < 40 else "o"
            ax.plot(xs, ys, style, ms=4, label=None if g is None else value_text(group, g))
        if log_x:
            ax.set_xscale("log")
            ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(figure))
        ax.set_title(narrow_note(figure, [r[figure] for r in rows]), fontsize=8, color="0.3")
        ax.grid(True, alpha=0.3)
        _plain(ax)
    if group:
        handles, texts = axes[0].get_legend_handles_labels()
        fig.legend(handles, texts, loc="outside lower center", ncols=min(len(groups), 10), fontsize="small",
                   title=quantity(group)[0], title_fontsize="small")
    return fig


def heatmaps_figure(rows, x, y, title, figures=FIGURES):
    """The six figures as heat maps over a grid of x (columns) and y (rows), values printed."""
    xs = sorted({r[x] for r in rows})
    ys = sorted({r[y] for r in rows})
    fig, axes = _panels(title, width=max(15, 1.6 * len(xs) + 3))
    for ax, figure in zip(axes, figures):
        z = np.full((len(ys), len(xs)), np.nan)
        for r in rows:
            z[ys.index(r[y]), xs.index(r[x])] = shown(figure, r[figure])
        im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
        lo, hi = (np.nanmin(z), np.nanmax(z)) if np.isfinite(z).any() else (math.nan, math.nan)  # all failed: blank
        fmt = f".{_digits(lo, hi)}g"
        for (i, j), v in np.ndenumerate(z):
            if not math.isnan(v):
                bright = hi > lo and (v - lo) / (hi - lo) > 0.6
                ax.text(j, i, f"{v:{fmt}}", ha="center", va="center", fontsize=6.5, color="k" if bright else "w")
        ax.set_xticks(range(len(xs)), [f"{shown(x, v):g}" for v in xs], rotation=45, fontsize=8)
        ax.set_yticks(range(len(ys)), [f"{shown(y, v):g}" for v in ys], fontsize=8)
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(y))
        note = narrow_note(figure, [r[figure] for r in rows], "colour scale")
        ax.set_title(label(figure) + (f"\n{note}" if note else ""), fontsize=10 if not note else 9)
        bar = fig.colorbar(im, ax=ax)
        bar.set_label(f"[{quantity(figure)[1]}]")
        _plain(bar.ax)
    return fig


def _save(fig, path):
    fig.savefig(path, dpi=110)
    plt.close(fig)


def lines(rows, x, group, title, path, figures=FIGURES):
    _save(lines_figure(rows, x, group, title, figures), path)


def heatmaps(rows, x, y, title, path, figures=FIGURES):
    _save(heatmaps_figure(rows, x, y, title, figures), path)


def plot_sweep(rows, swept, is_grid, out_dir, title, figures=FIGURES):
    """The sweep's PNGs in out_dir (the six `figures`, cosim's by default); returns their paths."""
    out_dir = Path(out_dir)
    paths = []
    pair = is_grid and len(swept) == 2
    for x in swept:
        group = next(n for n in swept if n != x) if pair else None
        path = out_dir / f"figures_vs_{x}.png"
        lines(rows, x, group, title, path, figures)
        paths.append(path)
    if pair:
        path = out_dir / "heatmaps.png"
        heatmaps(rows, swept[0], swept[1], title, path, figures)
        paths.append(path)
    return paths
