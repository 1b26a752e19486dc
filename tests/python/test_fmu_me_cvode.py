"""Model Exchange under fmpy's CVode (SUNDIALS BDF, dense difference-quotient Jacobian) to
t = 3 s, through the film's contacts, at fmpy's default tolerance (rtol 1e-5) and at 1e-6 and
1e-8:

* open loop with fmpy's simulate_fmu: the cross-check input (held past its end at 2 s), a
  sine torque, and a sine plus steps (input events);
* the chapter's experiment as a closed loop: the PD servo in the master, sampled every 1 ms
  (each sample a time event of our own CVode loop, written here after fmpy's simulateME), for
  the three films, against the Co-Simulation servo loop at 1 ms (the physics library's run of
  the same loop, which the FMU's Co-Simulation reproduces bit for bit, test_fmu_servo.py);
* ME (CVode rtol 1e-8) against CS (Dormand-Prince rtol 1e-9) on a smooth open-loop torque.

Every run counts fmi2CompletedIntegratorStep's closure events (the FMU asks for one when the
film's loop closure drifts past 1e-6 m, and event mode projects it back).
"""

import math
import time
from pathlib import Path

import fmpy.sundials
import numpy as np
import pytest
from fmpy import read_csv, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2Discard
from fmpy.sundials import CVodeSolver

GF_CM2 = 9.80665e-7  # N m^2 per gf cm^2
STOP = 3.0
CS_CLOSURE_LIMIT = 1e-5  # Co-Simulation's failure threshold [m]
ME_EVENT_CLOSURE = 1e-6  # past it the FMU asks for a projection event [m]
RTOLS = [None, 1e-6, 1e-8]  # None: fmpy's default (1e-5)
OUT = ["theta", "omega", "tau_applied", "tau_p", "I_F", "closure_residual", "F_hydro_y"]
# The works (continuous states in Model Exchange, whose derivatives are the powers), in the
# account's order: in = out, actuator + inertia change + closure = stored + the dissipations +
# thrust.
WORKS_IN = ["W_actuator", "W_inertia_change", "W_closure"]
WORKS_OUT = ["W_stored", "W_joint_damping", "W_contact_damping", "W_drag", "W_thrust", "W_wake"]
OUT += WORKS_IN + WORKS_OUT
DTYPE = [("time", np.float64), ("tau_A", np.float64)]


class FMU2Counting(FMU2Model):  # the FMU2 prefix: fmpy picks the API by class name
    """fmpy's FMU2Model, counting derivative evaluations and events."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.n_rhs = 0
        self.n_steps = 0  # fmi2CompletedIntegratorStep calls
        self.n_closure_events = 0  # ... that asked for an event
        self.n_projections = 0  # fmi2NewDiscreteStates that changed the states

    def getDerivatives(self, dx, nx):
        self.n_rhs += 1
        return super().getDerivatives(dx, nx)

    def completedIntegratorStep(self, *args, **kwargs):
        enter, term = super().completedIntegratorStep(*args, **kwargs)
        self.n_steps += 1
        self.n_closure_events += bool(enter)
        return enter, term

    def newDiscreteStates(self):
        info = super().newDiscreteStates()
        self.n_projections += bool(info[3])
        return info

    def counts(self):
        return (f"{self.n_steps} completed steps, {self.n_closure_events} closure events, "
                f"{self.n_projections} projections, {self.n_rhs} derivative evaluations")


def model(fmu_path, fmu_dir, name):
    md = read_model_description(fmu_path)
    fmu = FMU2Counting(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin",
                        instanceName=name)
    fmu.instantiate()
    return md, fmu


def rtol_id(rtol):
    return "rtol_default" if rtol is None else f"rtol_{rtol:g}"


def rtol_label(rtol):
    return "default (1e-5)" if rtol is None else f"{rtol:g}"


# ------------------------------------------------------------------------------------------
# Open loop, fmpy's simulate_fmu


def sine(t):
    return 0.04 * np.sin(2 * np.pi * 2 * t)


STEPS = [(0.75, 0.01), (1.5, -0.02), (2.25, 0.01)]  # (time, jump) of the sine-plus-steps input


def input_signal(kind, fmu_path):
    if kind == "crosscheck":
        # Written next to the FMU by fmu-build; ends at 2 s, fmpy holds the last value.
        sig = read_csv(Path(fmu_path).with_name("LaminatedFin_in.csv"))
        assert sig["time"][-1] == pytest.approx(2.0)
        return sig
    t = np.linspace(0.0, STOP, 3001)
    if kind == "sine":
        return np.array(list(zip(t, sine(t))), dtype=DTYPE)
    # A sine plus steps: the jumps are repeated time points (fmpy's input events).
    rows = []
    for k, tk in enumerate(t):
        level = sum(j for (ts, j) in STEPS if ts < tk - 1e-12)
        for ts, j in STEPS:
            if abs(tk - ts) < 1e-12:
                rows.append((tk, sine(tk) + level))
                level += j
        rows.append((tk, sine(tk) + level))
    return np.array(rows, dtype=DTYPE)


def on_grid(result, times):
    """The last row at each time of the grid (ME results repeat event instants)."""
    idx = [np.nonzero(np.abs(result["time"] - t) < 1e-9)[0][-1] for t in times]
    return result[idx]


_cs_cache = {}


def co_simulation(fmu_path, kind):
    if kind not in _cs_cache:
        _cs_cache[kind] = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=STOP,
                                       output_interval=1e-3, input=input_signal(kind, fmu_path),
                                       output=OUT)
    return _cs_cache[kind]


# Physical sanity against Co-Simulation (RK-Gill at 1 ms) [rad]. The inputs differ: CS holds
# each 1 ms sample over its step, fmpy's ME loop interpolates the signal but applies it only in
# CVode's root function and after each output step (its right-hand side does not), and the
# swings are large (up to +124 deg from rest for the cross-check input held at 0.043 N m): a
# half-sample shift of the torque alone moves theta by ~omega * 0.5 ms ~ 2e-3 rad. Seen: 2.0e-3
# to 4.5e-3 at rtol 1e-6 and 1e-8, 1.3e-2 to 1.8e-2 at fmpy's default 1e-5.
OPEN_LOOP_THETA_TOL = {None: 0.05, 1e-6: 0.01, 1e-8: 0.01}
# The actuator's work at 3 s against Co-Simulation's, relative, for the same reasons. Seen: 5e-3
# to 2.1e-2 at fmpy's default, 6e-4 to 7.7e-3 at 1e-6, 5e-5 to 4e-4 at 1e-8.
OPEN_LOOP_WORK_TOL = {None: 0.05, 1e-6: 0.01, 1e-8: 1e-3}


@pytest.mark.parametrize("rtol", RTOLS, ids=rtol_id)
@pytest.mark.parametrize("kind", ["crosscheck", "sine", "sine_steps"])
def test_open_loop_cvode_runs_to_3s(fmu_path, fmu_dir, kind, rtol, monkeypatch, figures):
    md, fmu = model(fmu_path, fmu_dir, f"me-{kind}")
    # simulate_fmu's CVode, with the right-hand side passing an fmi2Discard on to CVode as a
    # recoverable failure (fmpy's own callback cannot; see RetryingCVode). With the held
    # cross-check torque the fin turns far enough that a Newton iterate may fold a joint.
    monkeypatch.setattr(fmpy.sundials, "CVodeSolver", RetryingCVode)
    t0 = time.perf_counter()
    try:
        r = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                         stop_time=STOP, input=input_signal(kind, fmu_path), output=OUT,
                         model_description=md, fmu_instance=fmu)
    finally:
        wall = time.perf_counter() - t0
        counts = fmu.counts()
        fmu.freeInstance()
    cs = co_simulation(fmu_path, kind)
    m = on_grid(r, [t for t in r["time"] if abs(round(t * 1000) - t * 1000) < 1e-6])
    ref = cs[np.rint(m["time"] * 1000).astype(int)]
    d_theta = np.max(np.abs(m["theta"] - ref["theta"]))
    figures(f"ME CVode rtol {rtol_label(rtol)}, {kind}: reached t = {r['time'][-1]:.6f} s in {wall:.2f} s wall, "
          f"{counts}; max closure residual {np.max(r['closure_residual']):.3e} m; "
          f"theta {np.degrees(r['theta'].min() - np.pi / 2):+.2f}..{np.degrees(r['theta'].max() - np.pi / 2):+.2f} deg "
          f"from rest; max |theta_ME - theta_CS| = {d_theta:.3e} rad")
    # The works: integrated by CVode from the powers, they balance as the powers do, to the rate
    # solve's tolerance (1e-12 to 8e-10 of the actuator's work seen), and the actuator's comes
    # out as Co-Simulation's (RK-Gill's account) to the inputs' and the tolerance's difference.
    end = r[-1]
    w_act = end["W_actuator"]
    residual = sum(end[w] for w in WORKS_IN) - sum(end[w] for w in WORKS_OUT)
    d_work = abs(w_act - cs["W_actuator"][-1]) / abs(cs["W_actuator"][-1])
    figures(f"ME CVode rtol {rtol_label(rtol)}, {kind}: W_actuator {w_act:.6e} J (CS {cs['W_actuator'][-1]:.6e} J, "
            f"relative {d_work:.1e}); account residual {residual / w_act:.1e} of it")
    assert w_act > 1e-4
    assert abs(residual) < 1e-8 * w_act
    assert d_work < OPEN_LOOP_WORK_TOL[rtol]
    assert r["time"][-1] == pytest.approx(STOP, abs=1e-9)
    for name in OUT:
        assert np.all(np.isfinite(r[name])), name
    # Recorded samples include those just before a projection event, hence the CS bound.
    assert np.max(r["closure_residual"]) < CS_CLOSURE_LIMIT
    assert d_theta < OPEN_LOOP_THETA_TOL[rtol]


# ------------------------------------------------------------------------------------------
# The outer water's reactive force (k_A = 1): a long input, swimming

LONG_STOP = 10.0
LONG_STEPS = [(2.5, 0.01), (5.0, -0.02), (7.5, 0.01)]  # torque jumps [N m]
SWIM_STEPS = [(0.0, 0.2), (5.0, 0.1)]  # the swimming speed from each time on [m/s]


def long_input():
    """A sine torque plus steps and a swimming speed that steps down, over 10 s (the steps are
    repeated time points: fmpy's input events)."""
    def at(tk, after):
        tau = sine(tk) + sum(j for (ts, j) in LONG_STEPS if ts < tk - 1e-12 or (after and abs(ts - tk) < 1e-12))
        u = [v for (ts, v) in SWIM_STEPS if ts < tk - 1e-12 or (after and abs(ts - tk) < 1e-12)]
        return (tk, tau, u[-1] if u else SWIM_STEPS[0][1])

    rows = []
    for tk in np.linspace(0.0, LONG_STOP, 10001):
        if any(abs(tk - ts) < 1e-12 for ts, _ in LONG_STEPS + SWIM_STEPS[1:]):
            rows.append(at(tk, False))
        rows.append(at(tk, True))
    return np.array(rows, dtype=DTYPE + [("swim_speed", np.float64)])


LONG_OUT = OUT + ["thrust", "thrust_reactive", "P_wake"]


@pytest.mark.parametrize("rtol", [None, 1e-6], ids=rtol_id)
def test_the_reactive_force_runs_under_cvode_to_the_end_of_a_long_input(fmu_path, fmu_dir, rtol,
                                                                          monkeypatch, figures):
    """k_A = 1 swimming at 0.2 then 0.1 m/s under 10 s of a sine torque with steps: Model
    Exchange reaches the end, its works balance with the wake's (which takes a real share), and
    its angle follows Co-Simulation's."""
    md, fmu = model(fmu_path, fmu_dir, "me-reactive")
    monkeypatch.setattr(fmpy.sundials, "CVodeSolver", RetryingCVode)
    signal = long_input()
    t0 = time.perf_counter()
    try:
        r = simulate_fmu(fmu_path, fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                         stop_time=LONG_STOP, input=signal, output=LONG_OUT, start_values={"k_A": 1.0},
                         model_description=md, fmu_instance=fmu)
    finally:
        wall = time.perf_counter() - t0
        counts = fmu.counts()
        fmu.freeInstance()
    cs = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=LONG_STOP, output_interval=1e-3,
                      input=signal, output=LONG_OUT, start_values={"k_A": 1.0})
    m = on_grid(r, [t for t in r["time"] if abs(round(t * 1000) - t * 1000) < 1e-6])
    ref = cs[np.rint(m["time"] * 1000).astype(int)]
    d_theta = np.max(np.abs(m["theta"] - ref["theta"]))
    end = r[-1]
    w_act = end["W_actuator"]
    residual = sum(end[w] for w in WORKS_IN) - sum(end[w] for w in WORKS_OUT)
    figures(f"ME CVode rtol {rtol_label(rtol)}, k_A = 1, 10 s swimming: reached t = {r['time'][-1]:.6f} s "
            f"in {wall:.2f} s wall, {counts}; theta {np.degrees(r['theta'].min() - np.pi / 2):+.2f}.."
            f"{np.degrees(r['theta'].max() - np.pi / 2):+.2f} deg; max |theta_ME - theta_CS| = {d_theta:.3e} rad; "
            f"W_actuator {w_act:.4e} J, W_wake {end['W_wake']:.4e} J, W_thrust {end['W_thrust']:.4e} J, "
            f"account residual {residual / w_act:.1e} of W_actuator")
    assert r["time"][-1] == pytest.approx(LONG_STOP, abs=1e-9)
    for name in LONG_OUT:
        assert np.all(np.isfinite(r[name])), name
    assert np.max(r["closure_residual"]) < CS_CLOSURE_LIMIT
    assert abs(residual) < 1e-8 * w_act
    # The reactive force is on: the wake takes a real share of the work, and the thrust is
    # mostly reactive (the held torque steps swing the fin some 55 deg from rest, where the
    # stream brakes the plate: the useful work comes out negative over this input).
    reactive = np.mean(np.abs(cs["thrust_reactive"]))
    drag = np.mean(np.abs(cs["thrust"] - cs["thrust_reactive"]))
    figures(f"k_A = 1, 10 s swimming (CS): mean |thrust_reactive| {reactive:.3e} N, mean |thrust_drag| {drag:.3e} N")
    assert end["W_wake"] > 0.05 * w_act
    assert reactive > 5 * drag
    # The open-loop bounds, for the same reasons (seen over these 10 s: 3.6e-2 at fmpy's
    # default, 8.7e-3 at 1e-6).
    assert d_theta < OPEN_LOOP_THETA_TOL[rtol]


# ------------------------------------------------------------------------------------------
# Our own CVode loop (after fmpy's simulateME): time events at the master's instants


class Held:
    """The input object fmpy's CVodeSolver applies in its root function: the torque is set by
    the loop at its time events and held in between, so there is nothing to apply."""

    def apply(self, t, **kwargs):
        pass


class RetryingCVode(CVodeSolver):
    """fmpy's CVodeSolver whose right-hand side reports an fmi2Discard of the FMU to CVode as a
    recoverable failure (return 1: CVode retries with a smaller step), as FMI 2.0 (2.1.3) asks
    of a Model Exchange importer. fmpy's own callback has no failure path: an exception there
    leaves ctypes to return an undefined value."""

    def __init__(self, **kwargs):
        self.discards = 0
        super().__init__(**kwargs)

    def f(self, t, y, ydot, user_data):
        try:
            return super().f(t, y, ydot, user_data)
        except FMICallException as e:
            if e.status != fmi2Discard:
                raise
            self.discards += 1
            return 1


def start(fmu, params):
    """Initialisation and the initial event iteration; ends in continuous-time mode."""
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    if params:
        fmu.setReal(list(params), list(params.values()))
    fmu.exitInitializationMode()
    event_iteration(fmu)
    fmu.enterContinuousTimeMode()


def event_iteration(fmu):
    needed = True
    while needed:
        needed, terminate, _, _, _, _ = fmu.newDiscreteStates()
        assert not terminate


def me_loop(fmu, md, n_instants, period, rtol, torque=None, continuous=None, on_instant=None):
    """Runs an ME instance (in continuous-time mode, at t = 0) over n_instants periods. At each
    instant t_k = k * period, `on_instant(k, t_k)` runs, then, if `torque(k, t_k)` differs from
    the torque held, an input event sets it (in event mode; CVode restarts). Alternatively
    `continuous(t)` is the torque as a function of time, set with the time at every evaluation
    (a continuous input: no events). Between instants CVode steps to the next one; its state
    events (contact onset) and the FMU's step events (closure) are handled as fmpy does.
    Returns the number of state events."""
    vr_tau = next(v.valueReference for v in md.modelVariables if v.name == "tau_A")

    def set_time(t):
        fmu.setTime(t)
        if continuous is not None:
            fmu.setReal([vr_tau], [continuous(t)])

    solver = RetryingCVode(nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators,
                         get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                         get_dx=fmu.getDerivatives, get_z=fmu.getEventIndicators,
                         get_nominals=fmu.getNominalsOfContinuousStates, set_time=set_time,
                         input=Held(), startTime=0.0, relativeTolerance=rtol or 1e-5,
                         maxNumSteps=5000)
    state_events = 0
    held = None
    t = 0.0
    for k in range(n_instants + 1):
        t_k = k * period  # the instants, exactly (CVode returns at tout)
        set_time(t_k)
        if on_instant is not None:
            on_instant(k, t_k)
        if k == n_instants:
            break
        tau = None if torque is None else torque(k, t_k)
        if tau is not None and tau != held:
            fmu.enterEventMode()
            fmu.setReal([vr_tau], [tau])
            held = tau
            event_iteration(fmu)
            fmu.enterContinuousTimeMode()
            solver.reset(t_k)
        t = t_k
        t_next = (k + 1) * period
        while not math.isclose(t, t_next, rel_tol=0, abs_tol=1e-12):
            state_event, _, t = solver.step(t, t_next)
            set_time(t)
            step_event, terminate = fmu.completedIntegratorStep()
            assert not terminate
            if state_event or step_event:
                state_events += bool(state_event)
                fmu.enterEventMode()
                event_iteration(fmu)
                fmu.enterContinuousTimeMode()
                solver.reset(t)
    discards = solver.discards
    del solver
    return state_events, discards


def run_me_servo(fmu_path, fmu_dir, film, rtol):
    md, fmu = model(fmu_path, fmu_dir, f"me-servo-{film['ei_gfcm2']}")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = film["servo"]
    period = film["control_period"]
    n = round(film["t_end"] / period)
    theta = np.empty(n + 1)
    closure = np.empty(n + 1)
    cmd = {}

    def sample(k, t):
        th, om, cl = fmu.getReal([vr["theta"], vr["omega"], vr["closure_residual"]])
        theta[k], closure[k] = th, cl
        theta_d = s["center"] - s["amplitude"] * math.sin(2 * math.pi * s["frequency"] * t)
        cmd[k] = min(max(s["kp"] * (theta_d - th) - s["kd"] * om, -s["tau_max"]), s["tau_max"])

    t0 = time.perf_counter()
    try:
        start(fmu, {vr["EI"]: film["ei_gfcm2"] * GF_CM2})
        state_events, discards = me_loop(fmu, md, n, period, rtol, torque=lambda k, t: cmd[k],
                                         on_instant=sample)
    finally:
        wall = time.perf_counter() - t0
        counts = fmu.counts()
        fmu.freeInstance()
    times = np.arange(n + 1) * period
    win = times >= film["window_start"] - 1e-12
    return {
        "theta": theta,
        "closure_max": closure.max(),
        "amplitude_max_deg": math.degrees(theta[win].max() - math.pi / 2),
        "amplitude_min_deg": math.degrees(theta[win].min() - math.pi / 2),
        "wall": wall,
        "counts": f"{counts}, {state_events} state events, {discards} fmi2Discard retried",
    }


# The ME loop samples the same servo at the same 1 ms instants as the Co-Simulation loop and
# holds its torque likewise (an input event when it changes: CVode restarts there, from order
# 1); the two integrate the same equations (CVode to rtol, RK-Gill at 1 ms), so their theta
# trajectories agree to CVode's error, largest in the saturated start (bang-bang to 0.25 s).
# Seen over the three films: 4.9e-4..1.1e-3 (default), 6.6e-5..2.3e-4 (1e-6), 4.8e-6..1.1e-5
# (1e-8) rad. The bounds [rad]:
SERVO_THETA_TOL = {None: 3e-3, 1e-6: 5e-4, 1e-8: 3e-5}


@pytest.mark.parametrize("rtol", RTOLS, ids=rtol_id)
@pytest.mark.parametrize("k", [0, 1, 2], ids=["EI=3.14", "EI=31.4", "EI=314"])
def test_closed_servo_loop_in_model_exchange(fmu_path, fmu_dir, reference, k, rtol, figures):
    film = reference[k]
    got = run_me_servo(fmu_path, fmu_dir, film, rtol)
    d_theta = np.max(np.abs(got["theta"] - np.array(film["theta"])))
    figures(f"ME servo loop, EI = {film['ei_gfcm2']} gf cm2, CVode rtol {rtol_label(rtol)}: reached "
          f"t = {film['t_end']} s in {got['wall']:.2f} s wall, {got['counts']}; amplitude "
          f"{got['amplitude_min_deg']:+.4f} / {got['amplitude_max_deg']:+.4f} deg (CS loop "
          f"{film['amplitude_min_deg']:+.4f} / {film['amplitude_max_deg']:+.4f}); max closure "
          f"{got['closure_max']:.3e} m; max |theta_ME - theta_CS| = {d_theta:.3e} rad")
    assert np.all(np.isfinite(got["theta"]))
    assert got["closure_max"] <= ME_EVENT_CLOSURE
    # It tracks the servo's +-10 degrees after 0.5 s.
    for key in ["amplitude_max_deg", "amplitude_min_deg"]:
        assert 9.5 <= abs(got[key]) <= 10.5, key
    assert d_theta < SERVO_THETA_TOL[rtol]


# ------------------------------------------------------------------------------------------
# ME (CVode rtol 1e-8) against CS (Dormand-Prince rtol 1e-9) on a smooth open-loop torque


def smooth_torque(t):
    return 0.02 * math.sin(2 * math.pi * 1.5 * t) + 0.01 * math.sin(2 * math.pi * 3.5 * t + 0.3)


def dopri5_theta(md, fmu_dir, rtol, atol, n, period, h_cs):
    """theta at n + 1 instants `period` apart, from Co-Simulation with Dormand-Prince (rtol,
    atol, dt_internal 1 ms) over steps of h_cs, each holding `smooth_torque` at its midpoint."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    cs = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin",
                   instanceName=f"dopri5-{rtol:g}")
    cs.instantiate()
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    cs.setInteger([vr["integrator"]], [3])  # dopri5
    cs.setReal([vr["rtol"], vr["atol"], vr["dt_internal"]], [rtol, atol, 1e-3])
    cs.exitInitializationMode()
    theta = np.empty(n + 1)
    sub = round(period / h_cs)
    for k in range(n + 1):
        theta[k] = cs.getReal([vr["theta"]])[0]
        if k < n:
            for j in range(sub):
                t = k * period + j * h_cs
                cs.setReal([vr["tau_A"]], [smooth_torque(t + h_cs / 2)])
                cs.doStep(currentCommunicationPoint=t, communicationStepSize=h_cs)
    cs.terminate()
    cs.freeInstance()
    return theta


def test_model_exchange_and_dopri5_co_simulation_agree(fmu_path, fmu_dir, figures):
    """ME sees the torque as a continuous function of time (set with the time at every
    evaluation, no events: CVode never restarts); CS holds the torque of each step's midpoint
    over 0.1 ms steps (the midpoint rule: the hold's error is second order, ~1e-11 N m here).
    Sampled every 1 ms."""
    period, t_end, h_cs = 1e-3, 2.0, 1e-4
    n = round(t_end / period)
    md, me = model(fmu_path, fmu_dir, "me-vs-dopri5")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    theta_me = np.empty(n + 1)
    fc = [vr[f"f_contact[{j}]"] for j in range(1, 42)]
    f_max = [0.0]

    def sample(k, t):
        theta_me[k] = me.getReal([vr["theta"]])[0]
        f_max[0] = max(f_max[0], max(me.getReal(fc)))

    t0 = time.perf_counter()
    try:
        start(me, {vr["tau_A"]: smooth_torque(0.0)})
        state_events, discards = me_loop(me, md, n, period, 1e-8, continuous=smooth_torque,
                                         on_instant=sample)
    finally:
        wall_me = time.perf_counter() - t0
        counts = me.counts()
        me.freeInstance()

    t0 = time.perf_counter()
    theta_cs = dopri5_theta(md, fmu_dir, 1e-9, 1e-12, n, period, h_cs)
    wall_cs = time.perf_counter() - t0
    d = np.max(np.abs(theta_me - theta_cs))
    figures(f"ME (CVode rtol 1e-8, {wall_me:.2f} s wall, {counts}, {state_events} state events, {discards} fmi2Discard retried) vs "
          f"CS (dopri5 rtol 1e-9, atol 1e-12, dt_internal 1e-3, 0.1 ms steps, {wall_cs:.2f} s wall) "
          f"over {t_end} s: max |d theta| = {d:.3e} rad (theta range {np.ptp(theta_cs):.3f} rad, "
          f"peak contact force {f_max[0]:.3e} N)")
    assert np.all(np.isfinite(theta_me))
    assert d < 1e-6
