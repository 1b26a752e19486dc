"""Servo.fmu and Hull.fmu through fmpy, as a user of the swimming system meets them: fmpy's
validation passes, Model Exchange with CVode and Co-Simulation agree with the closed form of
the hull and with the servo's law, and the hull's ModelStructure says what its derivative
depends on."""

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

K_HULL = 0.5 * 1000.0 * 0.3 * 0.004  # 1/2 rho_w C_hull A_hull at the defaults [kg/m]
M_HULL = 0.4


@pytest.fixture(scope="session", params=["Servo", "Hull"])
def small_fmu(request, fmu_path):
    path = Path(fmu_path).with_name(f"{request.param}.fmu")
    assert path.exists(), f"{path} was not built (fmu-build writes it next to LaminatedFin.fmu)"
    return request.param, str(path)


def test_the_small_fmus_validate_and_declare_both_interfaces(small_fmu):
    name, path = small_fmu
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.modelName == name
    assert md.coSimulation.modelIdentifier == name
    assert md.modelExchange.modelIdentifier == name
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.providesDirectionalDerivative


def hull_speed(t, thrust):
    """U(t) from rest under a constant thrust."""
    s = math.sqrt(thrust * K_HULL) / M_HULL
    return math.sqrt(thrust / K_HULL) * np.tanh(s * t)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_hull_follows_the_closed_form(fmu_path, fmi_type, figures):
    path = str(Path(fmu_path).with_name("Hull.fmu"))
    thrust = 0.003
    signal = np.array([(0.0, thrust), (20.0, thrust)], dtype=[("time", float), ("thrust", float)])
    r = simulate_fmu(path, fmi_type=fmi_type, stop_time=20.0, output_interval=0.1, input=signal,
                     relative_tolerance=1e-10, output=["swim_speed", "distance", "hull_drag"])
    want = hull_speed(r["time"], thrust)
    err = np.max(np.abs(r["swim_speed"] - want))
    figures(f"Hull {fmi_type}: largest |U - U_exact| over 20 s = {err:.2e} m/s (U(20 s) = {want[-1]:.5f})")
    assert err < (1e-9 if fmi_type == "CoSimulation" else 1e-6)
    assert np.allclose(r["hull_drag"], K_HULL * r["swim_speed"] ** 2, rtol=1e-12, atol=0)


def test_the_hull_derivative_depends_on_its_speed_and_thrust(fmu_path):
    md = read_model_description(str(Path(fmu_path).with_name("Hull.fmu")))
    names = {v.valueReference: v.name for v in md.modelVariables}
    (du, dx) = md.derivatives
    assert du.variable.name == "der(swim_speed)"
    assert sorted(v.name for v in du.dependencies) == ["swim_speed", "thrust"]
    assert [v.name for v in dx.dependencies] == ["swim_speed"]
    assert "thrust" in names.values()


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_servo_commands_its_law(fmu_path, fmi_type):
    path = str(Path(fmu_path).with_name("Servo.fmu"))
    t = np.linspace(0.0, 1.0, 101)
    signal = np.array(list(zip(t, np.pi / 2 + 0.05 * np.sin(3 * t), 0.2 * np.cos(5 * t))),
                      dtype=[("time", float), ("theta", float), ("omega", float)])
    r = simulate_fmu(path, fmi_type=fmi_type, stop_time=1.0, output_interval=0.01, input=signal,
                     start_values={"K_P": 0.5}, output=["tau_A", "theta_ref"])
    ref = np.pi / 2 - np.pi / 18 * np.sin(2 * np.pi * 2.0 * r["time"])
    # fmpy interpolates the inputs linearly, as np.interp does. In Co-Simulation it sets them
    # at t_k and records the outputs after the step, at t_k+1: the servo's output there is
    # its law at time t_k+1 with the inputs of t_k (those it holds), but the first row, read
    # at t = 0 after initialisation.
    held = r["time"] - (0.01 if fmi_type == "CoSimulation" else 0.0)
    held[0] = 0.0
    theta = np.interp(held, t, signal["theta"])
    omega = np.interp(held, t, signal["omega"])
    want = np.clip(0.5 * (ref - theta) - 0.1 * omega, -0.0588, 0.0588)
    assert np.max(np.abs(r["theta_ref"] - ref)) < 1e-12
    assert np.max(np.abs(r["tau_A"] - want)) < 1e-9


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_servo_follows_a_gait_from_outside_or_a_squarer_one_of_its_own(fmu_path, fmi_type):
    """reference = input (2): the reference is the input theta_ref_in (a table here) and the
    command its PD law; squareness s: the built-in gait becomes tanh(s sin) / tanh(s)."""
    path = str(Path(fmu_path).with_name("Servo.fmu"))
    t = np.linspace(0.0, 1.0, 101)
    gait = np.pi / 2 + 0.2 * np.sign(np.sin(2 * np.pi * t)) * np.abs(np.sin(2 * np.pi * t)) ** 0.5
    signal = np.array(list(zip(t, np.full_like(t, np.pi / 2), np.zeros_like(t), gait)),
                      dtype=[("time", float), ("theta", float), ("omega", float), ("theta_ref_in", float)])
    r = simulate_fmu(path, fmi_type=fmi_type, stop_time=1.0, output_interval=0.01, input=signal,
                     start_values={"reference": 2, "K_P": 0.2}, output=["tau_A", "theta_ref"])
    held = r["time"] - (0.01 if fmi_type == "CoSimulation" else 0.0)
    held[0] = 0.0
    want = np.interp(held, t, gait)
    assert np.max(np.abs(r["theta_ref"] - want)) < 1e-12
    assert np.max(np.abs(r["tau_A"] - np.clip(0.2 * (want - np.pi / 2), -0.0588, 0.0588))) < 1e-12
    assert np.ptp(r["theta_ref"]) > 0.3  # it moved with the input
    # The built-in gait, squarer: same amplitude and period, another shape.
    s = 3.0
    r = simulate_fmu(path, fmi_type=fmi_type, stop_time=1.0, output_interval=0.01,
                     start_values={"squareness": s}, output=["theta_ref"])
    phase = 2 * np.pi * 2.0 * r["time"]
    want = np.pi / 2 - np.pi / 18 * np.tanh(s * np.sin(phase)) / np.tanh(s)
    assert np.max(np.abs(r["theta_ref"] - want)) < 1e-12
    assert np.max(np.abs(r["theta_ref"] - (np.pi / 2 - np.pi / 18 * np.sin(phase)))) > 0.01
