"""The pieces that need no FMU: the averaging window, the figures of known signals, the grid,
the Latin hypercube and the case keys."""

import math

import numpy as np
import pytest

from lamfin_sweep.cosim import figures, split_parameters, window
from lamfin_sweep.design import Range, case_key, cases, grid, latin_hypercube


def test_window_is_whole_cycles_after_the_first():
    assert window(3.0, 2.0, 1e-3) == (500, 3000)
    assert window(1.0, 3.0, 1e-3) == (333, 1000)
    assert window(2.9, 2.0, 1e-3) == (500, 2500)
    with pytest.raises(ValueError, match="2 or more"):
        window(0.9, 2.0, 1e-3)


def test_figures_of_known_signals():
    step, f = 1e-3, 2.0
    first, last = window(2.0, f, step)
    t = np.arange(last + 1) * step
    theta_d = math.pi / 2 - 0.2 * np.sin(2 * math.pi * f * t)
    theta = theta_d - 0.01  # a constant lag
    tau = 0.03 * np.cos(2 * math.pi * f * t)
    power = 0.5 + np.sin(2 * math.pi * f * t)  # mean 0.5 over whole cycles
    thrust = 0.25 + np.cos(4 * math.pi * f * t)  # mean 0.25
    got = figures(theta, theta_d, tau, power, thrust, first, last)
    assert got["mean_power"] == pytest.approx(0.5, abs=1e-12)
    assert got["mean_thrust"] == pytest.approx(0.25, abs=1e-12)
    assert got["thrust_per_watt"] == pytest.approx(0.5, abs=1e-11)
    assert got["peak_torque"] == pytest.approx(0.03, abs=1e-12)
    assert got["achieved_amplitude_deg"] == pytest.approx(math.degrees(0.2), rel=1e-5)
    assert got["rms_error_deg"] == pytest.approx(math.degrees(0.01), rel=1e-12)
    assert math.isnan(figures(theta, theta_d, tau, power - 1.0, thrust, first, last)["thrust_per_watt"])


def test_parameters_split_into_servo_and_fmu():
    servo, fmu = split_parameters({"EI_gfcm2": 31.4, "fin_length": 0.07, "K_P": 20.0})
    assert servo == {"K_P": 20.0, "K_D": 0.1, "amplitude_deg": 10.0, "frequency": 2.0}
    assert fmu == {"EI": 31.4 * 9.80665e-7, "fin_length": 0.07}


def test_grid_first_axis_slowest():
    assert grid({"a": [1, 2], "b": [3, 4, 5]}) == [
        {"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 1, "b": 5}, {"a": 2, "b": 3}, {"a": 2, "b": 4}, {"a": 2, "b": 5}]


def test_latin_hypercube_uses_every_stratum_once():
    n = 16
    points = latin_hypercube({"K_P": Range(10, 50), "EI": Range(1e-6, 1e-4, log=True)}, n, seed=3)
    assert points == latin_hypercube({"K_P": Range(10, 50), "EI": Range(1e-6, 1e-4, log=True)}, n, seed=3)
    kp = sorted(math.floor((p["K_P"] - 10) / 40 * n) for p in points)
    ei = sorted(math.floor((math.log10(p["EI"]) + 6) / 2 * n) for p in points)
    assert kp == list(range(n)) and ei == list(range(n))
    assert points != latin_hypercube({"K_P": Range(10, 50), "EI": Range(1e-6, 1e-4, log=True)}, n, seed=4)


def test_case_keys_tell_apart_what_changes_a_result():
    base = case_key({"EI": 1.0}, 3.0, 1e-3, "abc")
    assert base == case_key({"EI": 1.0}, 3.0, 1e-3, "abc")
    assert len({base, case_key({"EI": 2.0}, 3.0, 1e-3, "abc"), case_key({"EI": 1.0}, 2.0, 1e-3, "abc"),
                case_key({"EI": 1.0}, 3.0, 5e-4, "abc"), case_key({"EI": 1.0}, 3.0, 1e-3, "abd")}) == 5
    made = cases([{"EI": 1.0}, {"EI": 2.0, "K_P": 5.0}], {"K_P": 30.0}, 3.0, 1e-3, "abc")
    assert [c.params for c in made] == [{"K_P": 30.0, "EI": 1.0}, {"K_P": 5.0, "EI": 2.0}]
    assert [c.index for c in made] == [0, 1]
