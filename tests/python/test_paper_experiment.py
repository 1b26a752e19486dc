"""examples/paper_experiment.py runs headless on a shortened horizon, writes every file it
promises, and its table equals the CLI's (`lamfin run --all-films`) for the same horizon, to
the CLI's printed precision, printed as the CLI prints it and with a legend of its columns."""

import csv
import importlib.util
import re
import subprocess
from pathlib import Path

from conftest import ROOT, cargo
from PIL import Image

FILES = ["fig9_film.png", "fig10_tracking.png", "fig11_torque.png", "cycle.gif", "figures.csv"]


def load_example():
    spec = importlib.util.spec_from_file_location("paper_experiment", ROOT / "examples" / "paper_experiment.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cli_table(t_end):
    out = subprocess.run(
        [cargo(), "run", "--release", "-q", "--bin", "lamfin", "--", "run", "--all-films", "--t-end", str(t_end)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    rows = []
    for line in out.splitlines():
        words = line.split()
        try:
            values = [float(w) for w in words]
        except ValueError:
            continue
        if len(values) == 10:
            rows.append((words, values))
    return rows


def test_scientific_numbers_are_printed_the_rust_way():
    sci = load_example().sci
    assert [sci(v) for v in (5.9142e-4, 8.16e-4, 3.0769e-3, -2.5e-12, 1.0, 123456.0)] == [
        "5.9142e-4", "8.1600e-4", "3.0769e-3", "-2.5000e-12", "1.0000e0", "1.2346e5"]
    assert sci(1.56e-9, 2) == "1.56e-9"
    assert [sci(float(v)) for v in ("nan", "inf", "-inf")] == ["NaN", "inf", "-inf"]


def shape(word):
    """A printed number with its digits masked: 5.9142e-4 -> d.dddde-d."""
    return re.sub(r"\d", "d", word)


def test_example_writes_its_files_and_matches_the_cli(fmu_path, tmp_path, capsys):
    load_example().main(["--fmu", fmu_path, "--t-end", "1", "--out", str(tmp_path)])
    terminal = capsys.readouterr().out.splitlines()
    for name in FILES:
        assert (tmp_path / name).stat().st_size > 500, name
    for name in FILES[:3]:
        assert Image.open(tmp_path / name).size[0] > 400, name
    assert Image.open(tmp_path / "cycle.gif").n_frames > 10

    with open(tmp_path / "figures.csv") as f:
        rows = list(csv.DictReader(f))[1:]  # the second line holds the units
    cli = cli_table(1)
    assert len(rows) == len(cli) == 3
    # The CLI's columns: EI max min RMS sat(%) peak-f I_F-min I_F-max closure wall.
    fields = [("amplitude_max_deg", 1, 1), ("amplitude_min_deg", 2, 1), ("rms_tracking_error_deg", 3, 1),
              ("saturation_fraction", 4, 100), ("peak_contact_force", 5, 1), ("I_F_min", 6, 1), ("I_F_max", 7, 1)]
    for row, (words, values) in zip(rows, cli):
        assert float(row["EI_gfcm2"]) == values[0]
        for name, col, scale in fields:
            printed = words[col]
            mantissa = printed.split("e")[0]
            digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
            exponent = int(printed.split("e")[1]) if "e" in printed else 0
            half_unit = 0.5 * 10.0 ** (exponent - digits)
            assert abs(float(row[name]) * scale - values[col]) <= half_unit * (1 + 1e-9), (name, row[name], printed)

    # The example's table prints its numbers as the CLI's does (5.9142e-4, not 5.9142e-04),
    # and a legend of its columns under it.
    table = [line.split() for line in terminal if line.split()[:1] in (["3.14"], ["31.4"], ["314"])]
    assert len(table) == 3
    for words, (cli_words, _) in zip(table, cli):
        assert [shape(w) for w in words[6:8]] == [shape(w) for w in cli_words[6:8]] == ["d.dddde-d"] * 2
    legend = terminal[-3:-1]  # between the table and the "wrote ..." line
    assert legend[0].startswith("max, min: fin angle from rest (theta - 90 deg)") and "sat: " in legend[0]
    assert legend[1].startswith("peak f: ") and "I_F: " in legend[1]
