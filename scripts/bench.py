#!/usr/bin/env python3
"""Prints the benchmark tables (`scripts/bench.sh` runs criterion first, then this, in the venv
that has fmpy).

Table 1, from criterion's results: one derivative evaluation, one RK-Gill step and 10 s of the
chapter's experiment for film refinements m = 1..16 (median, ratio to m = 1, real-time factor).

Table 2, the FMU through fmpy (median of 5 runs each): Co-Simulation with 10 ms communication
steps and the chapter's servo computed at every step (RK-Gill with 1 ms internal steps, and
Dormand-Prince with steps up to 10 ms), as real-time factors.

Table 3, Model Exchange through fmpy's CVode (BDF, rtol 1e-6) under a sine torque: wall time,
derivative evaluations and Jacobians, with CVode's own difference-quotient Jacobian and with
one built from the FMU's directional derivatives (fmpy's CVode never asks for a Jacobian, so
a subclass installs one). `scripts/bench.py --me-only` prints Table 3 alone (the FMU built).
"""

import json
import math
import os
import platform
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CRITERION = os.path.join(ROOT, "target", "criterion")
REFINEMENTS = [1, 2, 4, 8, 16]


def median_ns(group, m):
    path = os.path.join(CRITERION, group, str(m), "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["median"]["point_estimate"]
    except FileNotFoundError:
        return None


def fmt_time(ns):
    if ns is None:
        return "-"
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def model_table():
    rows = []
    base = {g: median_ns(g, 1) for g in ("evaluation", "rk_gill_step", "experiment_10s")}
    if base["evaluation"] is None:
        sys.exit("no criterion results: run `cargo bench --bench model` first")
    print(f"Machine: {cpu_name()}, {os.cpu_count()} cores; criterion medians.")
    print()
    print("| m | joints | evaluation | ratio | RK-Gill step | ratio | 10 s experiment | ratio | real-time factor |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in REFINEMENTS:
        ev, st, ex = (median_ns(g, m) for g in ("evaluation", "rk_gill_step", "experiment_10s"))

        def ratio(v, g):
            return f"{v / base[g]:.1f}x" if v is not None and base[g] else "-"

        rtf = f"{10.0 / (ex * 1e-9):.0f}x" if ex else "-"
        print(
            f"| {m} | {40 * m + 1} | {fmt_time(ev)} | {ratio(ev, 'evaluation')} | {fmt_time(st)} | "
            f"{ratio(st, 'rk_gill_step')} | {fmt_time(ex)} | {ratio(ex, 'experiment_10s')} | {rtf} |"
        )
        rows.append((m, ev, st, ex))
    return rows


SERVO = dict(kp=30.0, kd=0.1, amplitude=math.pi / 18, frequency=2.0, tau_max=0.0588)


def servo_torque(t, theta, omega):
    s = SERVO
    ref = math.pi / 2 - s["amplitude"] * math.sin(2 * math.pi * s["frequency"] * t)
    tau = s["kp"] * (ref - theta) - s["kd"] * omega
    return max(-s["tau_max"], min(s["tau_max"], tau))


def cs_wall(fmu_path, integrator, dt_internal, t_end=10.0, h=0.01):
    """Wall time of an fmpy FMU2Slave loop: servo at every communication point, then doStep."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    from fmpy.logging import addLoggerProxy
    from ctypes import byref

    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    # The FMU logs its internal integration statistics at fmi2Terminate (category logEvents).
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: messages.append(message.decode()))
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    addLoggerProxy(byref(callbacks))
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    fmu.setDebugLogging(True, ["logEvents"])
    fmu.setupExperiment(startTime=0.0)
    fmu.setInteger([vr["integrator"]], [integrator])
    fmu.setReal([vr["dt_internal"]], [dt_internal])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    io = [vr["theta"], vr["omega"]]
    tau_vr = [vr["tau_A"]]
    steps = round(t_end / h)
    start = time.perf_counter()
    for k in range(steps):
        t = k * h
        theta, omega = fmu.getReal(io)
        fmu.setReal(tau_vr, [servo_torque(t, theta, omega)])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    wall = time.perf_counter() - start
    fmu.terminate()
    fmu.freeInstance()
    stats = next((m.split("internal integration: ", 1)[1] for m in messages
                  if "internal integration: " in m), "-")
    return wall, stats


def me_run(fmu_path, use_directional, t_end=1.0):
    """fmpy's Model Exchange with CVode; returns (wall, derivative evaluations, Jacobians)."""
    import ctypes

    import numpy as np
    import fmpy.sundials as sundials
    from fmpy import extract, read_model_description, simulate_fmu
    from fmpy.fmi2 import FMU2Model
    from fmpy.sundials.libraries import sundials_cvode, sundials_sunmatrixdense
    from fmpy.sundials.nvector_serial import NV_DATA_S
    from fmpy.sundials.sundials_nvector import N_Vector

    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    states = [d.variable.derivative.valueReference for d in md.derivatives]
    ders = [d.variable.valueReference for d in md.derivatives]
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="bench-me")
    fmu.instantiate()
    counts = {"derivatives": 0, "jacobians": 0}
    get_derivatives = fmu.getDerivatives

    def counted(dx, nx):
        counts["derivatives"] += 1
        return get_derivatives(dx, nx)

    fmu.getDerivatives = counted
    jac_type = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p,
                                ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                ctypes.c_void_p, ctypes.c_void_p)
    sundials_cvode.CVodeSetJacFn.argtypes = [ctypes.c_void_p, jac_type]
    sundials_sunmatrixdense.SUNDenseMatrix_Data.argtypes = [ctypes.c_void_p]
    sundials_sunmatrixdense.SUNDenseMatrix_Data.restype = ctypes.POINTER(ctypes.c_double)
    plain = sundials.CVodeSolver

    real_p = ctypes.POINTER(ctypes.c_double)
    unknown_refs = (ctypes.c_uint * len(ders))(*ders)
    known_refs = [(ctypes.c_uint * 1)(s) for s in states]
    seed = (ctypes.c_double * 1)(1.0)

    class WithJacobian(plain):
        """CVode with the Jacobian from the FMU's directional derivatives, column by column
        (one fmi2GetDirectionalDerivative per state, written straight into CVode's column-major
        dense matrix)."""

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.jac_ = jac_type(self.jacobian)
            sundials_cvode.CVodeSetJacFn(self.cvode_mem, self.jac_)

        def jacobian(self, t, y, fy, jac, user_data, tmp1, tmp2, tmp3):
            counts["jacobians"] += 1
            self.set_time(t)
            self.set_x(NV_DATA_S(ctypes.cast(y, N_Vector)), self.nx)
            base = ctypes.cast(sundials_sunmatrixdense.SUNDenseMatrix_Data(jac), ctypes.c_void_p).value
            for j, known in enumerate(known_refs):
                column = ctypes.cast(base + 8 * j * self.nx, real_p)
                fmu.fmi2GetDirectionalDerivative(fmu.component, unknown_refs, self.nx, known, 1,
                                                 seed, column)
            return 0

    t = np.linspace(0.0, t_end, 1001)
    # Every input gets a signal (fmpy warns of an input left without one): the torque, and
    # still water.
    signal = np.array(list(zip(t, 0.04 * np.sin(2 * np.pi * 2.0 * t), np.zeros_like(t))),
                      dtype=[("time", np.float64), ("tau_A", np.float64),
                             ("swim_speed", np.float64)])
    sundials.CVodeSolver = WithJacobian if use_directional else plain
    try:
        start = time.perf_counter()
        simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", stop_time=t_end,
                     relative_tolerance=1e-6, output_interval=1e-3, input=signal,
                     output=["theta"], fmu_instance=fmu)
        wall = time.perf_counter() - start
    finally:
        sundials.CVodeSolver = plain
    fmu.freeInstance()
    return wall, counts["derivatives"], counts["jacobians"]


def built_fmu():
    path = os.path.join(ROOT, "target", "fmu", "LaminatedFin.fmu")
    if not os.path.exists(path):
        sys.exit("no FMU: run `cargo run --release -p fmu-build` first")
    return path


def fmu_tables(rust_10s_ns):
    cs_table(built_fmu(), rust_10s_ns)
    me_table(built_fmu())


def cs_table(path, rust_10s_ns):
    print()
    print("FMU Co-Simulation through fmpy (FMU2Slave loop, 10 ms communication steps, servo at each):")
    print()
    print("| integrator | internal steps | wall for 10 s (median of 5) | real-time factor | vs the library's 10 s experiment | the FMU's count |")
    print("|---|---|---|---|---|---|")
    for name, integrator, dt in [("RK-Gill", 1, 1e-3), ("Dormand-Prince", 3, 1e-2)]:
        runs = [cs_wall(path, integrator, dt) for _ in range(5)]
        wall = statistics.median(r[0] for r in runs)
        rust = f"{(rust_10s_ns * 1e-9) / wall:.0%}" if rust_10s_ns else "-"
        limit = "1 ms" if integrator == 1 else "adaptive, <= 10 ms"
        print(f"| {name} | {limit} | {wall * 1e3:.0f} ms | {10.0 / wall:.0f}x | {rust} | {runs[0][1]} |")


def me_table(path):
    print()
    print("FMU Model Exchange through fmpy's CVode (BDF, rtol 1e-6), 1 s under a 0.04 N m, 2 Hz sine torque:")
    print()
    print("| Jacobian | wall (median of 5) | derivative evaluations | Jacobians |")
    print("|---|---|---|---|")
    for label, directional in [("CVode's difference quotients", False),
                               ("FMU's exact directional derivatives", True)]:
        runs = [me_run(path, directional) for _ in range(5)]
        wall = statistics.median(r[0] for r in runs)
        print(f"| {label} | {wall * 1e3:.0f} ms | {runs[0][1]} | {runs[0][2] if directional else '-'} |")


if __name__ == "__main__":
    if "--me-only" in sys.argv[1:]:
        me_table(built_fmu())  # Table 3 alone: needs the FMU, not criterion's results
    elif "--fmu-only" in sys.argv[1:]:
        fmu_tables(None)  # Tables 2 and 3: the FMU through fmpy, without criterion's results
    else:
        rows = model_table()
        fmu_tables(rows[0][3])
