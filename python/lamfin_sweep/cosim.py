"""One case: the chapter's PD servo driving the FMU in a Co-Simulation loop, and the
cycle-averaged figures of the run.

The servo is sampled at every communication point t_k = k * step (1 ms): it reads theta and
omega, computes tau_A = clamp(K_P (theta_d - theta) - K_D omega, +-tau_max) with
theta_d = pi/2 - A sin(2 pi f t), sets it, and the FMU holds it over the step. The outputs of
t_k are read after the torque is set (P_actuator depends on it).

Thrust convention: the body axis is +y, the fin's rest direction (pivot to tail tip), so the
body swims toward -y and the thrust on it is the water's force along -y: the fin's output
thrust, -F_hydro_y (the drag on the film) and, with the outer water's reactive force (k_A > 0),
-F_reactive_y.
"""

import math

import numpy as np
from fmpy.fmi1 import FMICallException

from .fmu import Instance, inspect, unpack  # noqa: F401  (inspect: the sweep's engine call)

GF_CM2 = 9.80665e-7  # N m^2 per gf cm^2

# Servo settings a case may set, and the chapter's values.
SERVO_DEFAULTS = {"K_P": 30.0, "K_D": 0.1, "amplitude_deg": 10.0, "frequency": 2.0}

# Names a case may use instead of an FMU parameter: name -> (FMU parameter, factor).
ALIASES = {"EI_gfcm2": ("EI", GF_CM2)}

# The units of the names that are not FMU parameters (an FMU parameter's is the FMU's).
UNITS = {"K_P": "N.m/rad", "K_D": "N.m.s/rad", "amplitude_deg": "deg", "frequency": "Hz", "EI_gfcm2": "gf.cm2"}

FIGURES = {
    "mean_thrust": "N",
    "mean_power": "W",
    "thrust_per_watt": "N/W",
    "peak_torque": "N.m",
    "achieved_amplitude_deg": "deg",
    "rms_error_deg": "deg",
}


def split_parameters(params):
    """(servo settings, FMU parameters) of a case's parameters, aliases resolved."""
    servo = dict(SERVO_DEFAULTS)
    fmu = {}
    for name, value in params.items():
        if name in SERVO_DEFAULTS:
            servo[name] = value
        elif name in ALIASES:
            target, factor = ALIASES[name]
            fmu[target] = value * factor
        else:
            fmu[name] = value
    return servo, fmu


def check_names(names, variables):
    """Refuse names that are neither servo settings, aliases nor FMU parameters."""
    unknown = [n for n in names if n not in SERVO_DEFAULTS and n not in ALIASES and not variables.is_parameter(n)]
    if unknown:
        known = sorted(SERVO_DEFAULTS) + sorted(ALIASES) + variables.parameter_names()
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)}; known: {', '.join(known)}")
    for alias, (target, _) in ALIASES.items():
        if alias in names and target in names:
            raise ValueError(f"{alias} and {target} name the same parameter; give one of them")


def unit(name, variables):
    """The unit of a case's name (a checked one), "" if it has none."""
    return UNITS[name] if name in UNITS else variables.unit(name)


def check_case(params, t_end, step, _variables):
    """Refuse a case whose horizon holds too few cycles, before any case runs."""
    servo, _ = split_parameters(params)
    window(t_end, servo["frequency"], step)


def window(t_end, frequency, step):
    """(first, last) sample index of the averaging window: whole cycles after the first."""
    cycles = math.floor(t_end * frequency + 1e-9)
    if cycles < 2:
        raise ValueError(f"t_end = {t_end} s holds {cycles} cycle(s) at {frequency} Hz; the figures need 2 or more")
    return round(1.0 / (frequency * step)), round(cycles / (frequency * step))


def figures(theta, theta_d, tau, power, thrust, first, last):
    """The cycle-averaged figures of sampled series, over samples first..last-1 (means) and
    first..last (extremes)."""
    mean = slice(first, last)
    ext = slice(first, last + 1)
    mean_thrust = float(np.mean(thrust[mean]))
    mean_power = float(np.mean(power[mean]))
    return {
        "mean_thrust": mean_thrust,
        "mean_power": mean_power,
        "thrust_per_watt": mean_thrust / mean_power if mean_power > 0 else math.nan,
        "peak_torque": float(np.max(np.abs(tau[ext]))),
        "achieved_amplitude_deg": math.degrees(float(np.max(theta[ext]) - np.min(theta[ext])) / 2),
        "rms_error_deg": math.degrees(math.sqrt(float(np.mean((theta_d[mean] - theta[mean]) ** 2)))),
    }


def _set_parameters(slave, variables, fmu_params):
    for name, value in fmu_params.items():
        if variables.element(name) is not None:
            raise ValueError(f"{name} is an element of an FMI 3.0 array, which this master cannot set alone")
        vr = [variables.vr(name)]
        kind = variables.type(name)
        if kind == "Real":
            slave.setReal(vr, [float(value)])
        elif kind in ("Integer", "Enumeration") and value == int(value):
            slave.setInteger(vr, [int(value)])
        else:
            raise ValueError(f"{name} ({kind}) cannot take {value}")


class CaseError(Exception):
    """An FMU call failed during a case; the message carries the FMU's log."""


def servo_run(unpacked, params, t_end, step, record, name="case"):
    """The chapter's servo driving the FMU for t_end seconds in steps of `step`.

    Returns the series sampled at every communication point t_k = k * step, k = 0..n: "t",
    "theta", "theta_d" (the reference), "tau_A" (the servo's command), "saturated" (the PD
    torque at or beyond the limit) and every output named in `record`, read after the torque
    is set. Raises ValueError (a parameter the FMU cannot take) or CaseError (the FMU
    refused a call, with the FMU's own words).
    """
    servo, fmu_params = split_parameters(params)
    variables = unpacked.variables
    tau_max = fmu_params.get("tau_max", variables.start("tau_max"))
    amplitude = math.radians(servo["amplitude_deg"])
    omega_ref = 2 * math.pi * servo["frequency"]
    kp, kd = servo["K_P"], servo["K_D"]
    vr_state = [variables.vr("theta"), variables.vr("omega")]
    vr_tau = [variables.vr("tau_A")]
    vr_out = [variables.vr(n) for n in record]

    n = round(t_end / step)
    series = {key: np.empty(n + 1) for key in ("t", "theta", "theta_d", "tau_A")}
    series["saturated"] = np.zeros(n + 1, dtype=bool)
    out = np.empty((n + 1, len(record)))
    instance = Instance(unpacked, name)
    slave = instance.slave
    try:
        slave.setupExperiment(startTime=0.0)
        _set_parameters(slave, variables, fmu_params)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        for k in range(n + 1):
            t = k * step
            th, om = slave.getReal(vr_state)
            ref = math.pi / 2 - amplitude * math.sin(omega_ref * t)
            pd = kp * (ref - th) - kd * om
            tau = min(max(pd, -tau_max), tau_max)
            slave.setReal(vr_tau, [tau])
            series["t"][k], series["theta"][k], series["theta_d"][k] = t, th, ref
            series["tau_A"][k], series["saturated"][k] = tau, abs(pd) >= tau_max
            if vr_out:
                out[k] = slave.getReal(vr_out)
            if k < n:
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        slave.terminate()
    except FMICallException as e:
        detail = instance.error_text()
        raise CaseError(f"{e} {detail}" if detail else str(e)) from e
    finally:
        instance.free()
    for i, name_out in enumerate(record):
        series[name_out] = out[:, i]
    return series


def simulate(unpacked, params, t_end, step, name="case"):
    """Run one case; returns status ("ok" or "failed"), message, and the figures (NaN when
    failed)."""
    servo, _ = split_parameters(params)
    first, last = window(t_end, servo["frequency"], step)
    record = ("tau_applied", "P_actuator", "thrust")
    try:
        s = servo_run(unpacked, params, last * step, step, record, name)
    except (ValueError, CaseError) as e:
        return failed_result(str(e))
    if not all(np.all(np.isfinite(s[k])) for k in ("theta",) + record):
        return failed_result("non-finite outputs")
    row = {"status": "ok", "message": ""}
    row.update(figures(s["theta"], s["theta_d"], s["tau_applied"], s["P_actuator"], s["thrust"], first, last))
    return row


def failed_result(message, figures=FIGURES):
    """The result of a case that did not finish: the message on one line, `figures` NaN."""
    row = {"status": "failed", "message": " ".join(message.split())}
    row.update(dict.fromkeys(figures, math.nan))
    return row


def run_case(fmu_file, params, t_end, step, name="case"):
    """A case on the FMU given as bytes (what a worker receives), unpacked once per process."""
    return simulate(unpack(fmu_file), params, t_end, step, name)
