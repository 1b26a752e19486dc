"""Sweeps on the built FMU: a LocalCluster of 2 workers gives the table of a serial run, byte
for byte; refused parameters and blow-ups are failed rows carrying the FMU's message; an
interrupted sweep resumes without redoing finished cases, and --retry-failed redoes the failed
ones (only); the table's headings and the terminal's give the units; the terminal's table
gives a failed case's reason; an FMU without the needed outputs is refused by name."""

import csv
import math
import zipfile

import pytest

from lamfin_sweep import cosim
from lamfin_sweep.cli import main, reason
from lamfin_sweep.design import grid
from lamfin_sweep.fmu import FmuError
from lamfin_sweep.runner import Sweep, run


def by_case(outcome):
    return {(r["EI_gfcm2"], r["amplitude_deg"]): r for r in outcome.rows}


def test_local_cluster_equals_serial_run(fmu_path, small_sweep, tmp_path):
    serial = run(fmu_path, small_sweep, tmp_path / "serial", serial=True, progress=False)
    local = run(fmu_path, small_sweep, tmp_path / "local", workers=2, progress=False)
    assert (local.ran, serial.ran) == (6, 6)
    assert local.table.read_bytes() == serial.table.read_bytes()

    rows = by_case(serial)
    for a in (5.0, 10.0):
        soft, stiff = rows[(3.14, a)], rows[(314.0, a)]
        assert soft["status"] == stiff["status"] == "ok"
        for r in (soft, stiff):
            assert abs(r["achieved_amplitude_deg"] - a) < 0.2  # the model tracks the reference closely
            assert r["rms_error_deg"] < 1.0
            assert 0 < r["peak_torque"] <= 0.0588
            assert r["mean_power"] > 0
            assert r["thrust_per_watt"] == r["mean_thrust"] / r["mean_power"]
    print({k: (r["mean_thrust"], r["mean_power"]) for k, r in rows.items()})


def test_refused_parameter_is_a_failed_row_with_the_fmu_message(fmu_path, small_sweep, tmp_path):
    outcome = run(fmu_path, small_sweep, tmp_path, serial=True, progress=False)
    assert outcome.failed == 2
    for a in (5.0, 10.0):
        r = by_case(outcome)[(-3.14, a)]
        assert r["status"] == "failed"
        assert "fmi2SetReal failed with status 3 (error)" in r["message"]
        assert "EI: must be positive" in r["message"]
        assert all(math.isnan(r[name]) for name in cosim.FIGURES)
    text = outcome.table.read_text()
    assert text.count("EI: must be positive") == 2


def test_a_design_outside_the_model_fails_its_row_with_the_range_and_the_others_run(fmu_path, tmp_path, capsys):
    # A fin past the bag's apex (fin_length's max, stated by the FMU), and one that fits the
    # bag upright but not at a start angle 17 degrees off (the range at the values set, checked
    # at fmi2ExitInitializationMode).
    sweep = Sweep(grid({"fin_length": [0.08, 0.2], "theta_start": [1.5707963267948966, 1.27]}), t_end=1.0)
    outcome = run(fmu_path, sweep, tmp_path, serial=True, progress=False)
    fits, tilted, long_, long_tilted = outcome.rows
    assert fits["status"] == "ok" and fits["mean_power"] > 0
    for r in (long_, long_tilted):
        assert r["status"] == "failed"
        assert "fmi2SetReal: fin_length: must be in (0, 0.0979" in r["message"]
        assert "must end inside the bag's rest shape" in r["message"]
    assert tilted["status"] == "failed"
    assert "fmi2ExitInitializationMode" in tilted["message"]
    assert "`fin_length` = 0.08: must be in (0, 0.028" in tilted["message"]
    assert outcome.failed == 3
    # The terminal's table gives each failed row its reason.
    main(["--fmu", str(fmu_path), "--out", str(tmp_path / "cli"), "--serial", "--no-progress", "--no-plots",
          "--t-end", "1", "--grid", "fin_length=0.08,0.2"])
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("  reason")
    assert any("failed" in l and "fin_length: must be in (0, 0.0979" in l for l in lines), lines


def test_the_fin_sweep_sweeps_the_outer_waters_added_mass(fmu_path, tmp_path):
    # k_A, the fin FMU's parameter, by name: the reactive force's thrust is many times the
    # drag's alone (docs/model.md: 20 to 60 times), and a negative k_A is refused by name.
    sweep = Sweep(grid({"k_A": [0.0, 1.0, -1.0]}), t_end=1.0)
    outcome = run(fmu_path, sweep, tmp_path, serial=True, progress=False)
    drag_only, reactive, negative = outcome.rows
    assert drag_only["status"] == reactive["status"] == "ok"
    assert reactive["mean_thrust"] > 10 * drag_only["mean_thrust"] > 0
    assert negative["status"] == "failed"
    assert "fmi2SetReal: k_A: must not be negative" in negative["message"]


def test_blow_up_is_a_failed_row_and_the_sweep_goes_on(fmu_path, tmp_path):
    sweep = Sweep(grid({"contact_stiffness": [1e7, 300.0], "integrator": [1.0, 2.5]}), t_end=1.0)
    outcome = run(fmu_path, sweep, tmp_path, serial=True, progress=False)
    blown, not_integer, fine, _ = outcome.rows
    assert not_integer["status"] == "failed" and not_integer["message"] == "integrator (Enumeration) cannot take 2.5"
    assert blown["status"] == "failed"
    assert blown["message"].startswith("fmi2DoStep failed with status 3 (error). fmi2DoStep: ")  # then the FMU's words
    assert "t = " in blown["message"]
    assert fine["status"] == "ok"


def test_interrupted_sweep_resumes_without_redoing_finished_cases(fmu_path, small_sweep, tmp_path, monkeypatch):
    reference = run(fmu_path, small_sweep, tmp_path / "reference", serial=True, progress=False)

    calls = []
    real = cosim.run_case

    def interrupted(*args):
        calls.append(args[1])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(cosim, "run_case", interrupted)
    out = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        run(fmu_path, small_sweep, out, serial=True, progress=False)
    assert len((out / "sweep.csv").read_text().splitlines()) == 1 + 2  # header, two finished cases

    # A row cut short (a kill during the write) is dropped and run again.
    with (out / "sweep.csv").open("a") as f:
        f.write("2,deadbeef,3.14")
    calls.clear()
    monkeypatch.setattr(cosim, "run_case", lambda *args: calls.append(args[1]) or real(*args))
    resumed = run(fmu_path, small_sweep, out, serial=True, progress=False)
    assert (resumed.skipped, resumed.ran) == (2, 4)
    assert len(calls) == 4
    assert resumed.table.read_bytes() == reference.table.read_bytes()

    again = run(fmu_path, small_sweep, out, serial=True, progress=False)
    assert (again.skipped, again.ran) == (6, 0)
    fresh = run(fmu_path, small_sweep, out, serial=True, progress=False, fresh=True)
    assert fresh.ran == 6


def test_rows_of_another_sweep_are_not_taken_as_done(fmu_path, small_sweep, tmp_path):
    run(fmu_path, small_sweep, tmp_path, serial=True, progress=False)
    longer = Sweep(small_sweep.points, small_sweep.fixed, t_end=1.5)
    outcome = run(fmu_path, longer, tmp_path, serial=True, progress=False, log=lambda _: None)
    assert (outcome.skipped, outcome.ran) == (0, 6)


def test_fmu_without_a_needed_output_is_refused_by_name(fmu_path, tmp_path, capsys):
    crippled = tmp_path / "Old.fmu"
    with zipfile.ZipFile(fmu_path) as src, zipfile.ZipFile(crippled, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'name="thrust"', b'name="thrust_renamed"')
            dst.writestr(item, data)
    with pytest.raises(FmuError, match="no output variable 'thrust'"):
        run(crippled, Sweep(grid({"EI_gfcm2": [3.14]}), t_end=1.0), tmp_path / "out", serial=True)
    assert main(["--fmu", str(crippled), "--serial", "--t-end", "1", "--out", str(tmp_path / "cli")]) == 2
    assert "no output variable 'thrust'" in capsys.readouterr().err


def test_unknown_parameter_is_refused_before_any_case_runs(fmu_path, tmp_path):
    with pytest.raises(ValueError, match="unknown parameter.*stiffness_of_film"):
        run(fmu_path, Sweep(grid({"stiffness_of_film": [1.0]}), t_end=1.0), tmp_path, serial=True)
    with pytest.raises(ValueError, match="EI_gfcm2 and EI name the same parameter"):
        run(fmu_path, Sweep(grid({"EI_gfcm2": [3.14]}), {"EI": 3e-6}, t_end=1.0), tmp_path, serial=True)
    assert not (tmp_path / "sweep.csv").exists()


def test_retry_failed_runs_the_failed_cases_again_and_only_them(fmu_path, small_sweep, tmp_path, monkeypatch):
    reference = run(fmu_path, small_sweep, tmp_path / "reference", serial=True, progress=False)

    real = cosim.run_case
    flaky = (314.0, 5.0)  # fails the first time, as a case whose worker died does

    def failing_once(*args):
        if (args[1]["EI_gfcm2"], args[1]["amplitude_deg"]) == flaky:
            return cosim.failed_result("worker died running the case")
        return real(*args)

    monkeypatch.setattr(cosim, "run_case", failing_once)
    out = tmp_path / "retried"
    assert run(fmu_path, small_sweep, out, serial=True, progress=False).failed == 3

    calls, logs = [], []
    monkeypatch.setattr(cosim, "run_case", lambda *args: calls.append(args[1]) or real(*args))
    resumed = run(fmu_path, small_sweep, out, serial=True, progress=False)
    assert (resumed.ran, resumed.failed, calls) == (0, 3, [])  # a plain resume keeps the failed rows
    retried = run(fmu_path, small_sweep, out, serial=True, progress=False, retry_failed=True, log=logs.append)
    assert (retried.skipped, retried.ran, retried.failed) == (3, 3, 2)
    assert sorted((p["EI_gfcm2"], p["amplitude_deg"]) for p in calls) == [(-3.14, 5.0), (-3.14, 10.0), flaky]
    assert by_case(retried)[flaky]["status"] == "ok"
    assert retried.table.read_bytes() == reference.table.read_bytes()
    assert f"retrying: 3 failed case(s) of {retried.table}" in logs


# The terminal table's two header lines and the CSV's header, for a sweep of EI_gfcm2.
NAMES = ["EI_gfcm2", "status", *cosim.FIGURES]
UNITS = ["gf.cm2", "N", "W", "N/W", "N.m", "deg", "deg"]
CSV_HEADER = ("case,key,EI_gfcm2 [gf.cm2],status,mean_thrust [N],mean_power [W],thrust_per_watt [N/W],"
              "peak_torque [N.m],achieved_amplitude_deg [deg],rms_error_deg [deg],message")


def terminal_rows(text, reasons=True):
    """{first cell: line} of the terminal table's rows (a line per case, its parameter first),
    after its line of names (ending in "reason" if `reasons`) and its line of units."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["EI_gfcm2", "status"])
    assert lines[start].split() == NAMES + ["reason"] * reasons
    assert lines[start + 1].split() == UNITS
    return {line.split()[0]: line for line in lines[start + 2:] if line.startswith(" ")}


def mark_failed(table, ei, message):
    """Edit the table: the row of EI_gfcm2 = ei becomes a failed row with `message`."""
    with table.open() as f:
        rows = list(csv.reader(f))
    header = rows[0]
    for row in rows[1:]:
        if float(row[header.index("EI_gfcm2 [gf.cm2]")]) == ei:
            row[header.index("status")], row[header.index("message")] = "failed", message
            for name, unit in cosim.FIGURES.items():
                row[header.index(f"{name} [{unit}]")] = "nan"
    with table.open("w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)


def by_row_figure(out, ei, figure="rms_error_deg [deg]"):
    """A figure (by its heading) of the row of EI_gfcm2 = ei in out/sweep.csv."""
    with (out / "sweep.csv").open() as f:
        return next(float(r[figure]) for r in csv.DictReader(f) if float(r["EI_gfcm2 [gf.cm2]"]) == ei)


def test_cli_prints_why_a_case_failed_and_retries_the_failed_ones(fmu_path, tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["--fmu", str(fmu_path), "--serial", "--grid", "EI_gfcm2=-3.14,3.14", "--t-end", "1", "--out", str(out),
            "--no-plots", "--no-progress"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "2 case(s): 2 run, 0 already done, 1 failed" in text
    rows = terminal_rows(text)
    assert rows["-3.14"].split()[1:8] == ["failed"] + ["nan"] * 6
    assert rows["-3.14"].endswith("  fmi2SetReal: EI: must be positive (got -0.0000030792881000000003)")
    assert rows["3.14"].split()[1] == "ok" and rows["3.14"].endswith(f"{by_row_figure(out, 3.14):14.6g}")
    original = (out / "sweep.csv").read_bytes()
    assert original.decode().splitlines()[0] == CSV_HEADER

    mark_failed(out / "sweep.csv", 3.14, "made to fail by the test")
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "2 case(s): 0 run, 2 already done, 2 failed" in text
    assert terminal_rows(text)["3.14"].endswith("  made to fail by the test")

    assert main([*args, "--retry-failed"]) == 0
    text = capsys.readouterr().out
    assert "retrying: 2 failed case(s)" in text
    assert "2 case(s): 2 run, 0 already done, 1 failed" in text
    assert terminal_rows(text)["3.14"].split()[1] == "ok"
    assert (out / "sweep.csv").read_bytes() == original

    with pytest.raises(SystemExit):
        main([*args, "--retry-failed", "--fresh"])
    assert "choose --fresh (every case again) or --retry-failed" in capsys.readouterr().err


def test_cli_table_gives_every_unit_and_no_reason_column_when_no_case_failed(fmu_path, tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["--fmu", str(fmu_path), "--serial", "--grid", "EI_gfcm2=3.14,314", "--grid", "fin_length=0.07,0.08",
            "--set", "K_D=0.1", "--t-end", "1", "--out", str(out), "--no-plots", "--no-progress"]
    assert main(args) == 0
    lines = capsys.readouterr().out.splitlines()
    names = ["EI_gfcm2", "fin_length", "status", *cosim.FIGURES]
    start = lines.index(next(line for line in lines if line.split()[:2] == names[:2]))
    assert lines[start].split() == names  # no "reason": every case ran
    assert lines[start + 1].split() == ["gf.cm2", "m"] + UNITS[1:]
    # Each unit stands over its column's values (right-aligned, as the names).
    units, first_row = lines[start + 1], lines[start + 2]
    assert len(units) == len(first_row) == len(lines[start])
    for unit in ("gf.cm2", "N.m", "deg"):
        end = units.index(unit) + len(unit)
        assert first_row[end - 1] != " " and first_row[end:end + 2] == "  "
    with (out / "sweep.csv").open() as f:
        header = next(csv.reader(f))
    assert header == ["case", "key", "EI_gfcm2 [gf.cm2]", "fin_length [m]", "K_D [N.m.s/rad]", "status",
                      *(f"{n} [{u}]" for n, u in cosim.FIGURES.items()), "message"]


def test_cli_without_a_table_lists_the_failed_cases_and_why(fmu_path, tmp_path, capsys):
    refused = ",".join(str(-i) for i in range(1, 62))  # 61 films, each refused at once
    args = ["--fmu", str(fmu_path), "--serial", "--grid", f"EI_gfcm2={refused}", "--t-end", "1",
            "--out", str(tmp_path), "--no-plots", "--no-progress"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "61 case(s): 61 run, 0 already done, 61 failed" in text
    assert "status" not in text  # no table
    assert "failed: case 0 (EI_gfcm2=-1): fmi2SetReal: EI: must be positive (got -0.00000098" in text
    assert "failed: case 9 (EI_gfcm2=-10): fmi2SetReal: EI: must be positive" in text
    assert "case 10 (" not in text
    assert "failed: 51 more case(s), see the table's message column" in text


def test_reason_drops_fmpy_words_on_the_call_and_cuts_long_messages():
    fmu_words = "fmi2DoStep: the simulation cannot go on at t = 0.048 s"
    assert reason(f"fmi2DoStep failed with status 3 (error). {fmu_words}") == fmu_words
    bare = "fmi2DoStep failed with status 3 (error)."  # no words of the FMU: kept as it is
    assert reason(bare) == bare
    assert reason("integrator (Enumeration) cannot take 2.5") == "integrator (Enumeration) cannot take 2.5"
    long = "x" * 200
    assert reason(long) == "x" * 149 + "…"
    assert reason(long, width=20) == "x" * 19 + "…"
