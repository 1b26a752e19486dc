"""The chapter's experiment driven through the FMU by an fmpy FMU2Slave loop (the PD servo at
1 ms, sample and hold), against the same experiment run by the physics library directly
(fmu-reference): the three-film table and the whole theta trajectory."""

import json
import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

# Tolerances: the FMU and the library integrate the same equations with the same RK-Gill steps
# and the same sequence of evaluations (outputs read after the torque is set, as the library's
# experiment does), so they agree bit for bit here (0.0 seen); the tolerances only allow for a
# different libm sin in the servo's reference between Python and Rust.
THETA_TOL = 1e-9  # rad, whole trajectory
DEG_TOL = 1e-6  # deg, amplitude and tracking figures
FORCE_TOL = 1e-6  # N
INERTIA_RTOL = 1e-9


def run_servo_loop(fmu_path, fmu_dir, film):
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fc = [vr[f"f_contact[{j}]"] for j in range(1, 42)]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin",
                    instanceName=f"servo-{film['ei_gfcm2']}")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    # The film's parameters come from the FMU's own resources (the chapter's three films).
    params = json.loads((fmu_dir / "resources" / f"film_EI_{film['ei_gfcm2']:g}_gfcm2.json").read_text())
    # Keyed by the FMU's variable names, the integrator as its enumeration value.
    reals = [(vr[k], v) for k, v in params.items() if k != "integrator"]
    fmu.setReal([r for r, _ in reals], [v for _, v in reals])
    fmu.setInteger([vr["integrator"]], [params["integrator"]])
    fmu.exitInitializationMode()
    assert fmu.getReal([vr["EI"]])[0] == pytest.approx(film["ei_gfcm2"] * 9.80665e-7, rel=1e-12)

    s = film["servo"]
    dt = film["control_period"]
    steps = round(film["t_end"] / dt)
    theta = np.empty(steps + 1)
    tau_a = np.empty(steps + 1)
    sat = np.zeros(steps + 1, dtype=bool)
    fmax = np.empty(steps + 1)
    i_f = np.empty(steps + 1)
    t_comm = 0.0  # accumulated like an importer's clock (drifts from k * dt)
    for k in range(steps + 1):
        t = k * dt
        th, om = fmu.getReal([vr["theta"], vr["omega"]])
        theta_d = s["center"] - s["amplitude"] * math.sin(2 * math.pi * s["frequency"] * t)
        pd = s["kp"] * (theta_d - th) - s["kd"] * om
        tau = min(max(pd, -s["tau_max"]), s["tau_max"])
        fmu.setReal([vr["tau_A"]], [tau])
        theta[k], tau_a[k], sat[k] = th, tau, abs(pd) >= s["tau_max"]
        fmax[k] = max(0.0, max(fmu.getReal(fc)))
        i_f[k] = fmu.getReal([vr["I_F"]])[0]
        if k < steps:
            fmu.doStep(currentCommunicationPoint=t_comm, communicationStepSize=dt)
            t_comm += dt
    fmu.terminate()
    fmu.freeInstance()
    times = np.arange(steps + 1) * dt
    win = times >= film["window_start"] - 1e-12
    err = np.array([s["center"] - s["amplitude"] * math.sin(2 * math.pi * s["frequency"] * t) for t in times]) - theta
    return {
        "theta": theta,
        "tau_a": tau_a,
        "amplitude_max_deg": math.degrees(theta[win].max() - math.pi / 2),
        "amplitude_min_deg": math.degrees(theta[win].min() - math.pi / 2),
        "rms_tracking_error_deg": math.degrees(math.sqrt(np.mean(err[win] ** 2))),
        "saturation_fraction": sat[win].mean(),
        "peak_contact_force": fmax.max(),
        "inertia_fluid_min": i_f.min(),
        "inertia_fluid_max": i_f.max(),
    }


@pytest.mark.parametrize("k", [0, 1, 2], ids=["EI=3.14", "EI=31.4", "EI=314"])
def test_servo_loop_reproduces_the_library(fmu_path, fmu_dir, reference, k, figures):
    ref = reference[k]
    got = run_servo_loop(fmu_path, fmu_dir, ref)
    d_theta = np.max(np.abs(got["theta"] - np.array(ref["theta"])))
    figures(f"EI = {ref['ei_gfcm2']} gf cm2: FMU amplitude {got['amplitude_min_deg']:+.6f} / "
          f"{got['amplitude_max_deg']:+.6f} deg (library {ref['amplitude_min_deg']:+.6f} / "
          f"{ref['amplitude_max_deg']:+.6f}), rms tracking {got['rms_tracking_error_deg']:.6f} deg "
          f"(library {ref['rms_tracking_error_deg']:.6f}), saturation {got['saturation_fraction']:.4f} "
          f"(library {ref['saturation_fraction']:.4f}), peak contact force {got['peak_contact_force']:.6f} N "
          f"(library {ref['peak_contact_force']:.6f}), I_F {got['inertia_fluid_min']:.6e}..{got['inertia_fluid_max']:.6e}; "
          f"max |theta_FMU - theta_lib| = {d_theta:.3e} rad over {ref['t_end']} s")
    assert len(got["theta"]) == len(ref["theta"])
    assert d_theta < THETA_TOL
    for key in ["amplitude_max_deg", "amplitude_min_deg", "rms_tracking_error_deg"]:
        assert abs(got[key] - ref[key]) < DEG_TOL, key
    assert got["saturation_fraction"] == ref["saturation_fraction"]
    assert abs(got["peak_contact_force"] - ref["peak_contact_force"]) < FORCE_TOL
    for key in ["inertia_fluid_min", "inertia_fluid_max"]:
        assert got[key] == pytest.approx(ref[key], rel=INERTIA_RTOL), key
