"""The FMI Cross-Check reference next to the FMU (LaminatedFin_in.csv, _ref.csv, _ref.opt,
written by fmu-build from the physics library) reproduced by fmpy from the FMU, as another
importer would check itself against it.

The norm: for every output of _ref.csv, the largest deviation over all reference samples,
divided by the output's peak-to-peak range in the reference.
- Co-Simulation at the _ref.opt's StepSize with _in.csv as input: within RelTol (1e-4). The FMU
  holds the input over each step, as the reference does, so it agrees to rounding.
- Model Exchange with fmpy's fixed-step Euler at 0.1 ms, the input linearly interpolated between
  the 1 ms samples of _in.csv (instead of held over each step): theta, omega and I_F within
  ME_TOL = 2e-2 of their range (measured about 7e-3, 6e-3, 4e-3; with a held input about 1.4e-3:
  most of it is the interpolated input leading the held one by half a step). tau_p is compared
  in RMS within ME_TAU_P_RMS = 0.1 of its range (measured 3.4e-2): its spikes at contact onsets
  depend on the integrator's step (the FMU's own CS with 0.1 ms internal steps differs from the
  1 ms reference by 0.74 of the range at one spike, in RMS by 1.7e-2), so a largest-deviation
  bound does not apply to it across integrators. fmpy's CVode is not used here: on this input it
  stops with "mxstep steps taken before reaching tout" (t = 0.61 s at rtol 1e-8, 1.11 s at
  rtol 1e-6) while the corner joints L16/L17 touch the fin's tip.
"""

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

ME_TOL = 2e-2
ME_TAU_P_RMS = 0.1
ME_STEP = 1e-4


@pytest.fixture(scope="module")
def crosscheck(fmu_path):
    fmu = Path(fmu_path)
    files = {s: fmu.with_name(fmu.stem + s) for s in ("_in.csv", "_ref.csv", "_ref.opt")}
    for path in files.values():
        assert path.exists(), f"{path} missing: cargo run --release -p fmu-build writes it"
    return {
        "opts": read_ref_opt_file(str(files["_ref.opt"])),
        "input": read_csv(str(files["_in.csv"])),
        "ref": read_csv(str(files["_ref.csv"])),
    }


def deviations(result, ref, rms=False):
    """Largest (or RMS) deviation of each output over the reference samples / its range there."""
    out = {}
    for name in ref.dtype.names[1:]:
        e = np.interp(ref["time"], result["time"], result[name]) - ref[name]
        norm = np.sqrt(np.mean(e**2)) if rms else np.max(np.abs(e))
        out[name] = float(norm / np.ptp(ref[name]))
    return out


def test_reference_files_follow_the_cross_check_rules(crosscheck):
    opts, inp, ref = crosscheck["opts"], crosscheck["input"], crosscheck["ref"]
    assert (opts["StartTime"], opts["StopTime"], opts["StepSize"]) == (0.0, 2.0, 0.001)
    assert 0 < opts["RelTol"] <= 1e-3
    assert inp.dtype.names == ("time", "tau_A", "swim_speed")
    assert (inp["swim_speed"] == 0).all()
    assert ref.dtype.names == ("time", "theta", "omega", "tau_p", "I_F")
    assert ref["time"][0] == opts["StartTime"] and ref["time"][-1] == opts["StopTime"]
    assert np.all(np.diff(inp["time"]) >= 0) and np.all(np.diff(ref["time"]) > 0)
    # The step: one duplicated instant, the left value then the right one.
    dup = np.nonzero(np.diff(inp["time"]) == 0)[0]
    assert len(dup) == 1 and inp["time"][dup[0]] == 1.0
    assert inp["tau_A"][dup[0] + 1] - inp["tau_A"][dup[0]] == pytest.approx(0.003)
    # The fin moves: the reference is not trivially flat.
    assert np.ptp(ref["theta"]) > 0.3 and np.ptp(ref["tau_p"]) > 0.01


def test_co_simulation_reproduces_the_reference_within_reltol(fmu_path, crosscheck, figures):
    opts, ref = crosscheck["opts"], crosscheck["ref"]
    result = simulate_fmu(
        fmu_path, fmi_type="CoSimulation", start_time=opts["StartTime"],
        stop_time=opts["StopTime"], output_interval=opts["StepSize"],
        input=crosscheck["input"], output=list(ref.dtype.names[1:]),
    )
    assert len(result) == len(ref)
    assert np.array_equal(result["time"], ref["time"])
    dev = deviations(result, ref)
    figures("CS deviation / range:", {k: f"{v:.1e}" for k, v in dev.items()}, f"(RelTol {opts['RelTol']})")
    for name, d in dev.items():
        assert d <= opts["RelTol"], (name, d)


def test_model_exchange_reproduces_the_reference_loosely(fmu_path, crosscheck, figures):
    opts, ref = crosscheck["opts"], crosscheck["ref"]
    result = simulate_fmu(
        fmu_path, fmi_type="ModelExchange", solver="Euler", step_size=ME_STEP,
        output_interval=ME_STEP, start_time=opts["StartTime"], stop_time=opts["StopTime"],
        input=crosscheck["input"], output=list(ref.dtype.names[1:]),
    )
    assert result["time"][-1] == pytest.approx(opts["StopTime"])
    dev, rms = deviations(result, ref), deviations(result, ref, rms=True)
    figures("ME deviation / range:", {k: f"{v:.1e}" for k, v in dev.items()},
          "RMS:", {k: f"{v:.1e}" for k, v in rms.items()},
          f"(tolerance {ME_TOL}; tau_p RMS {ME_TAU_P_RMS})")
    for name in ("theta", "omega", "I_F"):
        assert dev[name] <= ME_TOL, (name, dev[name])
    assert rms["tau_p"] <= ME_TAU_P_RMS, rms["tau_p"]
