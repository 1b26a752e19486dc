"""The sweep's plots, rendered from a small synthetic table (no FMU): every axis label is words
with a unit in brackets and no code name, no axis uses an offset or a scientific factor, the
legend names the grouping parameter in words with its unit, and a figure whose values spread
over a tiny fraction of their size says so."""

import itertools
import math
import re

import matplotlib.pyplot as plt
import pytest

from lamfin_sweep import plots
from lamfin_sweep.cosim import FIGURES

TITLE = "laminated fin, PD servo, 1 s per case"


def synthetic_rows():
    """A 3 x 2 grid of EI_gfcm2 x fin_length with figures of the sizes a real sweep gives
    (thrust of a few mN, an amplitude of 10.01-10.06 deg), an RMS error within 0.3031-0.3032 deg
    (which matplotlib would show as offsets from 0.303); the last case failed."""
    rows = []
    for i, (ei, length) in enumerate(itertools.product([3.14, 31.4, 314.0], [0.07, 0.09])):
        s = math.log10(ei)
        rows.append({
            "case": i, "status": "ok", "EI_gfcm2": ei, "fin_length": length,
            "mean_thrust": 0.001 + 0.05 * (length - 0.07) + 1e-4 * s,
            "mean_power": 0.002 + 0.2 * (length - 0.07) + 3e-4 * s,
            "thrust_per_watt": 0.59 - 0.1 * s,
            "peak_torque": 0.0346 - 0.004 * s,
            "achieved_amplitude_deg": 10.056 - 0.02 * s - 0.1 * (length - 0.07),
            "rms_error_deg": 0.30312 + 0.002 * (length - 0.07) + 1e-5 * s,  # matplotlib would offset it
        })
    rows[-1].update(status="failed", **dict.fromkeys(FIGURES, math.nan))  # left blank
    return rows


def drawn(fig):
    fig.canvas.draw()
    return fig


def axis_labels(fig):
    for ax in fig.axes:
        for text in (ax.get_xlabel(), ax.get_ylabel()):
            if text:
                yield text


@pytest.fixture(scope="module")
def figures():
    rows = synthetic_rows()
    figs = {
        "vs EI": plots.lines_figure(rows, "EI_gfcm2", "fin_length", TITLE),
        "vs fin length": plots.lines_figure(rows, "fin_length", "EI_gfcm2", TITLE),
        "points": plots.lines_figure(rows, "EI_gfcm2", None, TITLE),
        "heat maps": plots.heatmaps_figure(rows, "EI_gfcm2", "fin_length", TITLE),
    }
    yield {name: drawn(fig) for name, fig in figs.items()}
    plt.close("all")


def test_every_quantity_is_in_the_table_with_words_and_a_unit():
    for name in [*FIGURES, "EI_gfcm2", "EI", "fin_length", "tau_max", "K_P", "K_D", "amplitude_deg", "frequency"]:
        words, unit, scale = plots.QUANTITIES[name]
        assert "_" not in words and unit and scale > 0, name


def test_axis_labels_are_words_with_a_unit(figures):
    for name, fig in figures.items():
        labels = list(axis_labels(fig))
        assert len(labels) >= 12, name
        for text in labels:
            assert re.search(r"\[[^\]]+\]$", text), (name, text)
            assert "_" not in text, (name, text)
        assert {"film flexural rigidity EI [gf cm²]", "fin length [mm]"} & set(labels), name


def test_values_are_shown_in_their_display_units(figures):
    ylabels = [ax.get_ylabel() for ax in figures["vs EI"].axes]
    assert "mean thrust [mN]" in ylabels and "peak |actuator torque| [mN m]" in ylabels
    assert "fin length [mm]" in [ax.get_xlabel() for ax in figures["vs fin length"].axes]
    # The heat map's rows are fin lengths in mm.
    heat = figures["heat maps"].axes[0]
    assert [t.get_text() for t in heat.get_yticklabels()] == ["70", "90"]


def test_no_axis_uses_an_offset_or_a_scientific_factor(figures):
    for name, fig in figures.items():
        for ax in fig.axes:  # the heat maps' colour bars too
            for axis in (ax.xaxis, ax.yaxis):
                assert axis.get_major_formatter().get_offset() == "", (name, ax.get_ylabel())


def test_the_legend_names_the_group_in_words_with_its_unit(figures):
    legend = figures["vs EI"].legends[0]
    assert legend.get_title().get_text() == "fin length"
    assert [t.get_text() for t in legend.get_texts()] == ["70 mm", "90 mm"]
    legend = figures["vs fin length"].legends[0]
    assert legend.get_title().get_text() == "film flexural rigidity EI"
    assert [t.get_text() for t in legend.get_texts()] == ["3.14 gf cm²", "31.4 gf cm²", "314 gf cm²"]


def test_a_narrow_axis_says_so(figures):
    axes = dict(zip(FIGURES, figures["vs EI"].axes))
    note = axes["achieved_amplitude_deg"].get_title()
    assert note.startswith("narrow axis: all within 10.0") and "deg" in note, note
    assert axes["rms_error_deg"].get_title().startswith("narrow axis: all within 0.3031")
    assert axes["mean_thrust"].get_title() == ""  # spread over a factor of several
    heat = dict(zip(FIGURES, figures["heat maps"].axes))
    assert "narrow colour scale" in heat["achieved_amplitude_deg"].get_title()


def test_plot_sweep_writes_its_pngs(tmp_path):
    paths = plots.plot_sweep(synthetic_rows(), ["EI_gfcm2", "fin_length"], True, tmp_path, TITLE)
    assert [p.name for p in paths] == ["figures_vs_EI_gfcm2.png", "figures_vs_fin_length.png", "heatmaps.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
