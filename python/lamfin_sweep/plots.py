"""PNG plots of the figures across a sweep: for each swept parameter, the six figures against
it (one line per value of the other parameter of a two-parameter grid, points otherwise), and
for a two-parameter grid, heat maps of the six figures. Failed cases are left out (blank)."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

from .cosim import FIGURES  # noqa: E402

LABELS = {
    "mean_thrust": "mean thrust",
    "mean_power": "mean actuator power",
    "thrust_per_watt": "thrust per watt",
    "peak_torque": "peak |torque|",
    "achieved_amplitude_deg": "achieved amplitude",
    "rms_error_deg": "RMS tracking error",
}


# Units of the common sweep parameters, for axis labels.
PARAMETER_UNITS = {
    "EI_gfcm2": "gf.cm2", "EI": "N.m2", "fin_length": "m", "tau_max": "N.m", "K_P": "N.m/rad",
    "K_D": "N.m.s/rad", "amplitude_deg": "deg", "frequency": "Hz",
}


def _label(figure):
    return f"{LABELS[figure]} [{FIGURES[figure]}]"


def _axis(name):
    return f"{name} [{PARAMETER_UNITS[name]}]" if name in PARAMETER_UNITS else name


def _log_scale(values):
    v = [x for x in values if not math.isnan(x)]
    return bool(v) and min(v) > 0 and max(v) / min(v) >= 20


def _digits(lo, hi):
    """Significant digits that tell apart values spread over lo..hi (3 at least)."""
    big = max(abs(lo), abs(hi))
    if hi <= lo or big == 0:
        return 3
    return max(3, math.ceil(math.log10(big / (hi - lo))) + 2)


def _panels(title, width=15):
    fig, axes = plt.subplots(2, 3, figsize=(width, 8.5), layout="constrained")
    fig.suptitle(title)
    return fig, axes.ravel()


def lines(rows, x, group, title, path):
    """The six figures against parameter x; one line per value of `group` (or None)."""
    fig, axes = _panels(title)
    groups = sorted({r[group] for r in rows}) if group else [None]
    for ax, figure in zip(axes, FIGURES):
        for g in groups:
            sel = sorted((r for r in rows if group is None or r[group] == g), key=lambda r: r[x])
            xs = [r[x] for r in sel]
            ys = [r[figure] for r in sel]
            style = "o-" if group or len(xs) < 40 else "o"
            ax.plot(xs, ys, style, ms=4, label=None if g is None else f"{group} = {g:g}")
        if _log_scale([r[x] for r in rows]):
            ax.set_xscale("log")
        ax.set_xlabel(_axis(x))
        ax.set_ylabel(_label(figure))
        ax.grid(True, alpha=0.3)
    if group:
        axes[0].legend(fontsize="small")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def heatmaps(rows, x, y, title, path):
    """The six figures as heat maps over a grid of x (columns) and y (rows), values printed."""
    xs = sorted({r[x] for r in rows})
    ys = sorted({r[y] for r in rows})
    fig, axes = _panels(title, width=max(15, 1.6 * len(xs) + 3))
    for ax, figure in zip(axes, FIGURES):
        z = np.full((len(ys), len(xs)), np.nan)
        for r in rows:
            z[ys.index(r[y]), xs.index(r[x])] = r[figure]
        im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
        lo, hi = np.nanmin(z), np.nanmax(z)
        fmt = f".{_digits(lo, hi)}g"
        for (i, j), v in np.ndenumerate(z):
            if not math.isnan(v):
                bright = hi > lo and (v - lo) / (hi - lo) > 0.6
                ax.text(j, i, f"{v:{fmt}}", ha="center", va="center", fontsize=6.5, color="k" if bright else "w")
        ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs], rotation=45, fontsize=8)
        ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys], fontsize=8)
        ax.set_xlabel(_axis(x))
        ax.set_ylabel(_axis(y))
        ax.set_title(_label(figure), fontsize=10)
        fig.colorbar(im, ax=ax)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_sweep(rows, swept, is_grid, out_dir, title):
    """The sweep's PNGs in out_dir; returns their paths."""
    out_dir = Path(out_dir)
    paths = []
    pair = is_grid and len(swept) == 2
    for x in swept:
        group = next(n for n in swept if n != x) if pair else None
        path = out_dir / f"figures_vs_{x}.png"
        lines(rows, x, group, title, path)
        paths.append(path)
    if pair:
        path = out_dir / "heatmaps.png"
        heatmaps(rows, swept[0], swept[1], title, path)
        paths.append(path)
    return paths
