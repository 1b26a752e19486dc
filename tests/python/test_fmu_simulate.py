"""fmpy's simulate_fmu on the FMU in Co-Simulation and Model Exchange (fmpy's CVode) with a
torque input signal, and the agreement of the two."""

import numpy as np
import pytest
from fmpy import simulate_fmu

TAU_MAX = 0.0588
OUT = ["theta", "omega", "tau_applied", "tau_p", "I_F", "closure_residual", "f_contact[17]"]
# Piecewise-constant torque, switching on 1 ms control instants; the last level is beyond the
# actuator's limit, so the applied torque saturates.
LEVELS = [(0.0, 0.02), (0.1, -0.03), (0.2, 0.0), (0.25, 0.1)]
STOP = 0.4


def torque_signal():
    rows = []
    for k, (t, tau) in enumerate(LEVELS):
        t_next = LEVELS[k + 1][0] if k + 1 < len(LEVELS) else STOP
        rows += [(t, tau), (t_next, tau)]
    return np.array(rows, dtype=[("time", np.float64), ("tau_A", np.float64)])


def expected_torque(t):
    tau = [lv for (t0, lv) in LEVELS if t0 <= t + 1e-12][-1]
    return np.clip(tau, -TAU_MAX, TAU_MAX)


def on_grid(result, times):
    """The last row at each time of the grid (ME results repeat event instants)."""
    idx = [np.nonzero(np.abs(result["time"] - t) < 1e-9)[0][-1] for t in times]
    return result[idx]


@pytest.fixture(scope="module")
def cs(fmu_path):
    return simulate_fmu(
        fmu_path, fmi_type="CoSimulation", stop_time=STOP, output_interval=1e-3,
        input=torque_signal(), output=OUT,
    )


@pytest.fixture(scope="module")
def cs_fine(fmu_path):
    return simulate_fmu(
        fmu_path, fmi_type="CoSimulation", stop_time=STOP, output_interval=1e-3,
        input=torque_signal(), output=OUT, start_values={"dt_internal": 1e-4},
    )


@pytest.fixture(scope="module")
def me(fmu_path):
    return simulate_fmu(
        fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
        stop_time=STOP, output_interval=1e-3, input=torque_signal(), output=OUT,
    )


def check_run(r):
    assert r["time"][-1] == pytest.approx(STOP)
    for name in OUT:
        assert np.all(np.isfinite(r[name])), name
    # The applied torque is the input clamped to the limit (away from the switching instants).
    for row in r:
        t = row["time"]
        if min(abs(t - t0) for (t0, _) in LEVELS[1:]) > 1e-6:
            assert row["tau_applied"] == pytest.approx(expected_torque(t), abs=1e-12), t
    # The fin answers the torque: it turns counter-clockwise under +0.02, then back.
    i1 = np.searchsorted(r["time"], 0.1)
    assert r["theta"][i1] > r["theta"][0] + 0.05
    assert r["omega"][i1 - 1] > 0.5
    assert np.max(r["closure_residual"]) < 1e-8


def test_co_simulation_with_torque_input(cs):
    check_run(cs)


def test_model_exchange_cvode_with_torque_input(me):
    check_run(me)


def differences(cs, me):
    m = on_grid(me, cs["time"])
    return (
        np.max(np.abs(cs["theta"] - m["theta"])),
        np.max(np.abs(cs["omega"] - m["omega"])),
        np.max(np.abs(cs["I_F"] - m["I_F"])) / np.max(cs["I_F"]),
        np.max(np.abs(cs["tau_p"] - m["tau_p"])),
    )


def test_model_exchange_and_co_simulation_agree(cs, cs_fine, me, figures):
    for label, run in [("RK-Gill, dt_internal 1 ms", cs), ("RK-Gill, dt_internal 0.1 ms", cs_fine)]:
        d = differences(run, me)
        figures(f"ME (CVode, rtol 1e-8) vs CS ({label}) over {STOP} s: "
              f"max |d theta| = {d[0]:.3e} rad, max |d omega| = {d[1]:.3e} rad/s, "
              f"max |d I_F|/I_F = {d[2]:.3e}, max |d tau_p| = {d[3]:.3e} N.m "
              f"(theta range {np.ptp(run['theta']):.3f} rad)")
    # At 1 ms RK-Gill's own error dominates: the tip-corner joints on the stadium's far-side
    # caps make the contact up to four times stiffer, near the step's stability edge
    # (measured: 2.0e-5 rad, 7.2e-4 rad/s, 7.6e-5 of I_F, 4.7e-4 N m). At 0.1 ms the two
    # interfaces agree to CVode's tolerance (measured: 8.9e-7 rad, 2.0e-5 rad/s, 1.3e-6 of
    # I_F, 1.4e-5 N m), and every figure shrinks with the step.
    d = differences(cs, me)
    assert d[0] < 4e-5 and d[1] < 2e-3 and d[2] < 2e-4 and d[3] < 1e-3
    fine = differences(cs_fine, me)
    assert fine[0] < 2e-6 and fine[1] < 1e-4 and fine[2] < 5e-6 and fine[3] < 1e-4
    assert all(f < c for f, c in zip(fine, d))


@pytest.mark.parametrize("ei", [3.14, 31.4, 314.0])
def test_model_exchange_from_exact_rest_under_a_sine_torque(fmu_path, ei, figures):
    """Regression: from the exact equilibrium with zero torque, CVode's difference-quotient
    Jacobian needs derivatives that are a function of the state alone (no warm-start history):
    with them it runs, and follows Co-Simulation (which holds the input over each 1 ms step,
    where ME interpolates it linearly)."""
    t = np.linspace(0.0, 1.0, 1001)
    sig = np.array(list(zip(t, 0.04 * np.sin(2 * np.pi * 2 * t))), dtype=[("time", np.float64), ("tau_A", np.float64)])
    start = {"EI": ei * 9.80665e-7}
    me = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-6,
                      stop_time=1.0, output_interval=1e-3, input=sig, start_values=start, output=["theta"])
    cs = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=1.0, output_interval=1e-3,
                      input=sig, start_values=start, output=["theta"])
    d = np.degrees(np.max(np.abs(on_grid(me, cs["time"])["theta"] - cs["theta"])))
    figures(f"EI = {ei}: ME from rest vs CS, max |d theta| = {d:.3e} deg "
          f"(swing {np.degrees(np.ptp(cs['theta'])):.1f} deg)")
    assert d < 0.5
