"""The FMI 3.0 FMUs (target/fmu/fmi3/*.fmu) as an FMI 3.0 user checks them through fmpy, against
the FMI 2.0 FMUs of the same shared library (so the physics is the same, bit for bit):

* fmpy's validation passes; the model description is FMI 3.0, with the arrays and their
  dimension, `time` the independent variable, the event indicators the array contact_depth,
  and, arrays expanded, the FMI 2.0 description's variables and value references;
* the fin in Model Exchange (fmpy's CVode at rtol 1e-6 and 1e-8) and in Co-Simulation over 3 s
  of a sine-plus-step torque while swimming (swim_speed 0.05 m/s, k_A = 1: the reactive force
  on) gives the FMI 2.0 FMU's results;
* the arrays read through fmpy's low-level API (FMU3Model, FMU3Slave) are the FMI 2.0 scalars
  at the same state, and the enumeration `integrator` is an Int64;
* at a state in contact, the adjoint derivatives are the transposed directional derivatives,
  both are central differences of the derivatives and outputs, and the Jacobian's non-zeros
  are among the per-element dependencies (fmi3GetVariableDependencies);
* the servo (CS) and the hull (CS and ME) give the FMI 2.0 FMUs' results;
* Co-Simulation instantiated with eventModeUsed = true is refused, naming hasEventMode.

The FMI 3.0 FMUs sit in fmi3/ beside the FMI 2.0 ones ($LAMFIN_FMU's directory). A missing one
skips the tests that need it, saying how to build it; with LAMFIN_REQUIRE_ALL=1 (CI) it fails
them instead.
"""

import ctypes
import os
import time
import xml.etree.ElementTree as ET
import zipfile
from ctypes import byref, c_size_t
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3DependencyKind, fmi3ValueReference
from fmpy.validation import validate_fmu

N = 41  # film joints at refinement 1: the arrays' length
ARRAYS = ["f_contact", "x_joint", "y_joint", "q", "der(q)", "contact_depth"]
VR_TIME = 1073741824
VR_CONTACT_DEPTH = 1073741825
STOP = 3.0
SWIM_SPEED = 0.05  # [m/s]
START = {"k_A": 1.0}  # the outer water's reactive force on: thrust depends on the torque too
STEP_AT, STEP = 1.5, 0.01  # the torque's step [s], [N m]
ME_OUTPUT = 5e-3  # Model Exchange's output interval [s] (fmpy's CVode returns there)
MODELS = ["LaminatedFin", "Servo", "Hull"]


# ------------------------------------------------------------------------------------------
# The FMUs



def unit_of(v):
    """A variable's unit: its own, else its declared type's (how the FMI 3.0 FMUs give it)."""
    if v.unit is not None:
        return v.unit
    return v.declaredType.unit if v.declaredType is not None else None


def display_unit_of(v):
    """A variable's display unit: its own, else its declared type's."""
    if v.displayUnit is not None:
        return v.displayUnit
    return v.declaredType.displayUnit if v.declaredType is not None else None


def fmu_file(path):
    """`path` if it is there; else the test fails under LAMFIN_REQUIRE_ALL=1 and skips
    otherwise, saying what builds it."""
    path = Path(path)
    if not path.is_file():
        why = (f"{path} is missing: `cargo run --release -p fmu-build` writes the FMI 2.0 FMUs to "
               "target/fmu/ and the FMI 3.0 ones to target/fmu/fmi3/")
        if os.environ.get("LAMFIN_REQUIRE_ALL", "0") == "1":
            pytest.fail(f"{why} (LAMFIN_REQUIRE_ALL=1: nothing may be skipped)")
        pytest.skip(why)
    return str(path)


def fmi2_file(fmu_path, model):
    return fmu_file(Path(fmu_path).with_name(f"{model}.fmu"))


def fmi3_file(fmu_path, model):
    """The FMI 3.0 FMU of `model`: fmi3/ in the FMI 2.0 fin's directory, the same file name (the
    fin's as $LAMFIN_FMU names it)."""
    name = Path(fmu_path).name if model == "LaminatedFin" else f"{model}.fmu"
    return fmu_file(Path(fmu_path).parent / "fmi3" / name)


@pytest.fixture(scope="module")
def fin3(fmu_path):
    return fmi3_file(fmu_path, "LaminatedFin")


@pytest.fixture(scope="module")
def md2(fmu_path):
    return read_model_description(fmu_path)


@pytest.fixture(scope="module")
def md3(fin3):
    return read_model_description(fin3)


@pytest.fixture(scope="module")
def dir2(fmu_dir):
    return str(fmu_dir)  # conftest's: the FMI 2.0 fin unpacked


@pytest.fixture(scope="module")
def dir3(fin3, tmp_path_factory):
    return extract(fin3, unzipdir=str(tmp_path_factory.mktemp("fmi3-fin")))


def vrs_of(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def scalar_names(name, n=N):
    """The FMI 2.0 names of an FMI 3.0 array's elements: x_joint[k], der(q[k])."""
    if name.startswith("der(") and name.endswith(")"):
        return [f"der({name[4:-1]}[{k}])" for k in range(1, n + 1)]
    return [f"{name}[{k}]" for k in range(1, n + 1)]


# ------------------------------------------------------------------------------------------
# 1. Validation and the model description


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_fmi3_fmu(fmu_path, model):
    path = fmi3_file(fmu_path, model)
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.fmiVersion == "3.0"
    assert md.modelName == model
    assert md.modelExchange.modelIdentifier == model
    assert md.coSimulation.modelIdentifier == model


def fmi3_capabilities(path):
    """The interface elements' attributes as the XML states them (fmpy 0.3.32 reads FMI 3.0's
    providesDirectionalDerivatives under FMI 2.0's singular name, so it reports False)."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {e.tag: e.attrib for e in root if e.tag in ("ModelExchange", "CoSimulation")}


def expanded(md3):
    """The FMI 3.0 variables but time and the event indicators, arrays expanded to their
    elements (the k-th at the array's value reference + k - 1), in document order."""
    out = []
    for v in md3.modelVariables:
        if v.causality == "independent" or v.valueReference == VR_CONTACT_DEPTH:
            continue
        if v.shape:
            (n,) = v.shape
            out += [(name, v.valueReference + k, v) for k, name in enumerate(scalar_names(v.name, n))]
        else:
            out.append((v.name, v.valueReference, v))
    return out


def number(x):
    return None if x is None else float(x)


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_description_has_the_fmi2_variables(fmu_path, model):
    path2, path3 = fmi2_file(fmu_path, model), fmi3_file(fmu_path, model)
    md2, md3 = read_model_description(path2), read_model_description(path3)
    by_name = {v.name: v for v in md3.modelVariables}

    # time: the one independent variable, a Float64 in s without a start value.
    independent = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.valueReference, v.type, unit_of(v), v.start) for v in independent] == \
        [("time", VR_TIME, "Float64", "s", None)]

    # The arrays, with their dimension (the fin only).
    arrays = {v.name: v for v in md3.modelVariables if v.dimensions}
    if model == "LaminatedFin":
        assert sorted(arrays) == sorted(ARRAYS)
        for name, v in arrays.items():
            assert v.shape == (N,), name
            assert [int(d.start) for d in v.dimensions] == [N], name
        assert by_name["der(q)"].derivative is by_name["q"]
        assert [e.variable.name for e in md3.eventIndicators] == ["contact_depth"]
        assert by_name["contact_depth"].valueReference == VR_CONTACT_DEPTH
        assert md3.numberOfEventIndicators == N
    else:
        assert arrays == {}
        assert md3.eventIndicators == []

    # The same variables, value references and attributes as FMI 2.0, arrays expanded.
    got = expanded(md3)
    assert [(name, vr) for name, vr, _ in got] == [(v.name, v.valueReference) for v in md2.modelVariables]
    for (name, _, v3), v2 in zip(got, md2.modelVariables):
        assert {"Real": "Float64"}.get(v2.type, v2.type) == v3.type, name
        assert (v2.causality, v2.variability, v2.initial) == (v3.causality, v3.variability, v3.initial), name
        # FMI 3.0 declares the unit and display unit through the unit's Float64Type.
        assert v3.unit is None and v3.displayUnit is None, name
        assert (v2.unit, v2.displayUnit) == (unit_of(v3), display_unit_of(v3)), name
        assert (number(v2.start), number(v2.min), number(v2.max)) == \
               (number(v3.start), number(v3.min), number(v3.max)), name
        if v2.declaredType is not None:
            assert v3.declaredType is not None and v3.declaredType.name == v2.declaredType.name, name
            assert [(i.name, i.value) for i in v2.declaredType.items] == \
                   [(i.name, i.value) for i in v3.declaredType.items], name
        if not v3.shape:
            assert v2.description == v3.description, name
    # The states: the derivatives' order and the state count.
    assert md3.numberOfContinuousStates == md2.numberOfContinuousStates
    states3 = [n for d in md3.derivatives for n in
               (scalar_names(d.variable.derivative.name, d.variable.shape[0]) if d.variable.shape
                else [d.variable.derivative.name])]
    assert states3 == [d.variable.derivative.name for d in md2.derivatives]
    assert [o.variable.name for o in md3.outputs] == \
        list(dict.fromkeys(o.variable.name.split("[")[0] for o in md2.outputs))

    # The capabilities FMI 3.0 adds.
    caps = fmi3_capabilities(path3)
    for kind in ("ModelExchange", "CoSimulation"):
        for attr in ("providesDirectionalDerivatives", "providesAdjointDerivatives",
                     "providesPerElementDependencies", "canGetAndSetFMUState"):
            assert caps[kind].get(attr) == "true", (kind, attr)
    assert caps["CoSimulation"].get("hasEventMode") == "false"


# ------------------------------------------------------------------------------------------
# 2. The fin's runs, FMI 3.0 against FMI 2.0


def torque(t, after=True):
    """A sine plus a step at STEP_AT (before it at the step's instant unless `after`)."""
    on = t > STEP_AT + 1e-12 or (after and abs(t - STEP_AT) < 1e-12)
    return 0.04 * np.sin(2 * np.pi * 2.0 * t) + (STEP if on else 0.0)


def input_signal():
    rows = []
    for t in np.linspace(0.0, STOP, 3001):
        if abs(t - STEP_AT) < 1e-12:
            rows.append((t, torque(t, after=False), SWIM_SPEED))  # a repeated instant: an input event
        rows.append((t, torque(t), SWIM_SPEED))
    return np.array(rows, dtype=[("time", np.float64), ("tau_A", np.float64), ("swim_speed", np.float64)])


SCALARS = ["theta", "omega", "tau_applied", "tau_p", "thrust", "thrust_reactive", "F_hydro_y",
           "closure_residual", "W_actuator", "W_wake"]
FIN_ARRAYS = ["x_joint", "y_joint", "f_contact"]


def columns2(r, name):
    """An FMI 3.0 output from FMI 2.0's result: a scalar column, or the (n, 41) array of the
    scalars of an array."""
    if name in FIN_ARRAYS:
        return np.stack([r[s] for s in scalar_names(name)], axis=1)
    return r[name]


_runs = {}


def fin_run(path, md, fmi_type, rtol=None):
    """simulate_fmu of the fin over the input; FMI 2.0's outputs are the arrays' scalars. (The
    model description, read once, is passed in: fmpy would read and validate it again.)"""
    key = (path, fmi_type, rtol)
    if key not in _runs:
        out = SCALARS + (FIN_ARRAYS if md.fmiVersion == "3.0" else
                         [s for a in FIN_ARRAYS for s in scalar_names(a)])
        kw = (dict(solver="CVode", relative_tolerance=rtol, output_interval=ME_OUTPUT)
              if fmi_type == "ModelExchange" else dict(output_interval=1e-3))
        t0 = time.perf_counter()
        r = simulate_fmu(path, fmi_type=fmi_type, stop_time=STOP, input=input_signal(),
                         start_values=START, output=out, model_description=md, **kw)
        _runs[key] = (r, time.perf_counter() - t0)
    return _runs[key]


def on_grid(r, times):
    """The last row at each time of the grid (ME results repeat event instants)."""
    return r[[np.nonzero(np.abs(r["time"] - t) < 1e-9)[0][-1] for t in times]]


def event_instants(r):
    return int(np.sum(np.diff(r["time"]) == 0.0))


def largest_differences(r3, r2):
    """max |FMI 3.0 - FMI 2.0| of each output, and the output's max |value| (its scale)."""
    out = {}
    for name in SCALARS + FIN_ARRAYS:
        a, b = r3[name], columns2(r2, name)
        assert a.shape == b.shape, name
        out[name] = (float(np.max(np.abs(a - b))), float(np.max(np.abs(b))))
    return out


def test_co_simulation_gives_the_fmi2_results(fmu_path, fin3, md2, md3, figures):
    """RK-Gill at 1 ms steps in both: the same library's arithmetic on the same inputs, so the
    same numbers; asked to 1e-12 of each output's largest value."""
    r2, w2 = fin_run(fmu_path, md2, "CoSimulation")
    r3, w3 = fin_run(fin3, md3, "CoSimulation")
    assert r3["x_joint"].shape == (len(r3), N)
    assert np.array_equal(r3["time"], r2["time"])
    d = largest_differences(r3, r2)
    worst = max(diff / scale for diff, scale in d.values() if scale > 0)
    figures(f"CS over {STOP} s, {len(r3)} rows: FMI 3.0 {w3:.2f} s wall, FMI 2.0 {w2:.2f} s; largest "
            f"|difference| / scale {worst:.1e} over {len(d)} outputs (bitwise equal: "
            f"{all(diff == 0 for diff, _ in d.values())})")
    for name, (diff, scale) in d.items():
        assert diff <= 1e-12 * scale, (name, diff, scale)
    # The run exercises what it compares: contact, swinging, the reactive thrust.
    assert np.max(r3["f_contact"]) > 0.1
    assert np.ptp(r3["theta"]) > 0.5
    assert np.max(np.abs(r3["thrust_reactive"])) > 0.01


# The bound in Model Exchange. fmpy runs both versions through the same simulateME loop, which
# makes the same calls in the same order (FMI 3.0's function names for FMI 2.0's), and the
# library computes the same numbers, so CVode takes the same steps and the results are equal
# (seen: bitwise). What a difference could be: a last-bit one in an evaluation that leaves
# CVode's steps as they were stays at the level of its local error control, rtol |y|; one that
# changes the steps changes the input the right-hand side sees (fmpy applies the input only at
# the output points and in CVode's root function) and moves the result by that sampling's
# effect, ~8e-3 of theta's range (the runs at rtol 1e-6 and 1e-8 differ by that, recorded
# below, not asserted; under a constant torque they differ by 6e-5 of it); a real difference of the FMI 3.0 interface (a state, a derivative or
# an event indicator out of place) moves it by far more. The bound asserted, rtol times each
# output's largest value on the output grid, admits the first and none of the others.
@pytest.mark.parametrize("rtol", [1e-6, 1e-8], ids=["rtol_1e-6", "rtol_1e-8"])
def test_model_exchange_gives_the_fmi2_results(fmu_path, fin3, md2, md3, rtol, figures):
    r2, w2 = fin_run(fmu_path, md2, "ModelExchange", rtol)
    r3, w3 = fin_run(fin3, md3, "ModelExchange", rtol)
    assert r3["time"][-1] == pytest.approx(STOP, abs=1e-9)
    assert r3["x_joint"].shape == (len(r3), N)
    grid = np.round(np.arange(0.0, STOP + 1e-9, ME_OUTPUT), 12)
    g2, g3 = on_grid(r2, grid), on_grid(r3, grid)
    d = largest_differences(g3, g2)
    worst = max(diff / scale for diff, scale in d.values() if scale > 0)
    line = (f"ME CVode rtol {rtol:g} over {STOP} s: FMI 3.0 {w3:.2f} s wall, FMI 2.0 {w2:.2f} s; "
            f"{len(r3)} rows ({event_instants(r3)} event instants; FMI 2.0 {len(r2)}, "
            f"{event_instants(r2)}); largest |difference| / scale on the grid {worst:.1e} "
            f"(bitwise equal: {all(diff == 0 for diff, _ in d.values())})")
    if rtol == 1e-8 and (fin3, "ModelExchange", 1e-6) in _runs:
        coarse = on_grid(_runs[(fin3, "ModelExchange", 1e-6)][0], grid)
        line += (f"; rtol 1e-6 vs 1e-8 (not asserted): max |d theta| "
                 f"{np.max(np.abs(coarse['theta'] - g3['theta'])) / np.ptp(g3['theta']):.1e} of its range")
    figures(line)
    for name, (diff, scale) in d.items():
        assert diff <= rtol * scale, (name, diff, scale)
    # The same events: the contact onsets the event indicators (the array contact_depth in FMI
    # 3.0) locate, and the input's step.
    assert event_instants(r3) == event_instants(r2) >= 1
    assert np.max(g3["f_contact"]) > 0.1


# ------------------------------------------------------------------------------------------
# 3. The arrays through the low-level API, against the FMI 2.0 scalars


TAU_HELD = 0.03  # the torque under which the fin is driven into the film [N m]
T_CONTACT = 0.5  # [s]
WORKS = ["W_actuator", "W_joint_damping", "W_contact_damping", "W_drag", "W_inertia_change",
         "W_closure", "W_stored", "W_thrust", "W_wake"]


def slave3(md, d, name):
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="LaminatedFin", instanceName=name)
    fmu.instantiate()
    return fmu


def model3(md, d, name):
    fmu = FMU3Model(guid=md.guid, unzipDirectory=d, modelIdentifier="LaminatedFin", instanceName=name)
    fmu.instantiate()
    return fmu


@pytest.fixture(scope="module")
def contact_state(md3, dir3):
    """The states (FMI order: theta, omega, q[1..41], the works) after T_CONTACT s of the held
    torque while swimming, from FMI 3.0 Co-Simulation (RK-Gill, 1 ms): the fin is in the film."""
    vr = vrs_of(md3)
    cs = slave3(md3, dir3, "to-contact")
    try:
        cs.enterInitializationMode(startTime=0.0)
        cs.setFloat64([vr["k_A"]], [START["k_A"]])
        cs.setFloat64([vr["tau_A"], vr["swim_speed"]], [TAU_HELD, SWIM_SPEED])
        cs.exitInitializationMode()
        for k in range(round(T_CONTACT / 1e-3)):
            cs.doStep(k * 1e-3, 1e-3)
        x = (cs.getFloat64([vr["theta"], vr["omega"]]) + cs.getFloat64([vr["q"]], N)
             + cs.getFloat64([vr[w] for w in WORKS]))
        f = cs.getFloat64([vr["f_contact"]], N)
        cs.terminate()
    finally:
        cs.freeInstance()
    assert max(f) > 0.05, "the fin should press into the film"
    return np.array(x)


def start_me(fmu, vr, x, version):
    """An ME instance initialised as the run to the contact state was, then in continuous-time
    mode at T_CONTACT with the states x."""
    if version == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["k_A"], vr["tau_A"], vr["swim_speed"]], [START["k_A"], TAU_HELD, SWIM_SPEED])
        fmu.exitInitializationMode()
        assert not fmu.newDiscreteStates()[0]
    else:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setFloat64([vr["k_A"], vr["tau_A"], vr["swim_speed"]], [START["k_A"], TAU_HELD, SWIM_SPEED])
        fmu.exitInitializationMode()
        assert not fmu.updateDiscreteStates()[0]
    fmu.enterContinuousTimeMode()
    fmu.setTime(T_CONTACT)
    fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))


def test_arrays_read_in_model_exchange_are_the_fmi2_scalars(fmu_path, md2, md3, dir2, dir3, contact_state):
    """The same library evaluating the same state: every element is the FMI 2.0 scalar, exactly."""
    vr2, vr3 = vrs_of(md2), vrs_of(md3)
    n = len(contact_state)
    me2 = FMU2Model(guid=md2.guid, unzipDirectory=dir2, modelIdentifier="LaminatedFin", instanceName="me2")
    me2.instantiate()
    me3 = model3(md3, dir3, "me3")
    try:
        start_me(me2, vr2, contact_state, 2)
        start_me(me3, vr3, contact_state, 3)
        assert me3.getNumberOfContinuousStates() == n
        assert me3.getNumberOfEventIndicators() == N
        for name in ["f_contact", "x_joint", "y_joint", "q", "der(q)"]:
            got = me3.getFloat64([vr3[name]], N)
            assert got == me2.getReal([vr2[s] for s in scalar_names(name)]), name
        assert me3.getFloat64([vr3["q"]], N) == list(contact_state[2:2 + N])
        # The event indicators: the array contact_depth, fmi3GetEventIndicators, fmi2's.
        z2, z3 = (ctypes.c_double * N)(), (ctypes.c_double * N)()
        me2.getEventIndicators(z2, N)
        me3.getEventIndicators(z3, N)
        assert list(z3) == list(z2) == me3.getFloat64([VR_CONTACT_DEPTH], N)
        assert max(z3) > 0, "some joint in contact"
        # The state derivatives, and der(q) among them.
        dx2, dx3 = (ctypes.c_double * n)(), (ctypes.c_double * n)()
        me2.getDerivatives(dx2, n)
        me3.getContinuousStateDerivatives(dx3, n)
        assert list(dx3) == list(dx2)
        assert me3.getFloat64([vr3["der(q)"]], N) == list(dx3)[2:2 + N]
        # Several value references in one call: the values of each, in order; time too.
        mixed = me3.getFloat64([vr3["theta"], vr3["x_joint"], VR_TIME, VR_CONTACT_DEPTH, vr3["thrust"]],
                               1 + N + 1 + N + 1)
        assert mixed == (me3.getFloat64([vr3["theta"]]) + me3.getFloat64([vr3["x_joint"]], N) + [T_CONTACT]
                         + list(z3) + me2.getReal([vr2["thrust"]]))
    finally:
        me2.freeInstance()
        me3.freeInstance()


def test_arrays_read_in_co_simulation_are_the_fmi2_scalars(fmu_path, md2, md3, dir2, dir3, figures):
    """Both versions stepped side by side (RK4 chosen through the enumeration, an Int64 in FMI
    3.0): at every 50 ms the arrays are the FMI 2.0 scalars (to 1e-12 of each array's largest
    value, as the runs above; seen: equal)."""
    vr2, vr3 = vrs_of(md2), vrs_of(md3)
    cs2 = FMU2Slave(guid=md2.guid, unzipDirectory=dir2, modelIdentifier="LaminatedFin", instanceName="cs2")
    cs2.instantiate()
    cs3 = slave3(md3, dir3, "cs3")
    names = ["f_contact", "x_joint", "y_joint", "q"]
    worst, checked, contact = 0.0, 0, 0.0
    try:
        cs2.setupExperiment(startTime=0.0)
        cs2.enterInitializationMode()
        cs2.setReal([vr2["k_A"]], [START["k_A"]])
        cs2.setInteger([vr2["integrator"]], [2])
        cs2.exitInitializationMode()
        cs3.enterInitializationMode(startTime=0.0)
        assert cs3.getInt64([vr3["integrator"]]) == [1]  # rk_gill, the start value
        cs3.setFloat64([vr3["k_A"]], [START["k_A"]])
        cs3.setInt64([vr3["integrator"]], [2])  # rk4
        assert cs3.getInt64([vr3["integrator"]]) == [2]
        cs3.exitInitializationMode()
        assert cs3.getInt64([vr3["integrator"]]) == cs2.getInteger([vr2["integrator"]]) == [2]
        h = 1e-3
        for k in range(500):
            t = k * h
            u = [torque(t), SWIM_SPEED]
            cs2.setReal([vr2["tau_A"], vr2["swim_speed"]], u)
            cs3.setFloat64([vr3["tau_A"], vr3["swim_speed"]], u)
            cs2.doStep(t, h)
            cs3.doStep(t, h)
            if (k + 1) % 50:
                continue
            got = cs3.getFloat64([vr3[a] for a in names], len(names) * N)
            want = cs2.getReal([vr2[s] for a in names for s in scalar_names(a)])
            for j, name in enumerate(names):
                g, w = np.array(got[j * N:(j + 1) * N]), np.array(want[j * N:(j + 1) * N])
                scale = np.max(np.abs(w))
                assert np.max(np.abs(g - w)) <= 1e-12 * scale, (name, (k + 1) * h)
                worst = max(worst, np.max(np.abs(g - w)) / scale if scale else 0.0)
            contact = max(contact, max(got[:N]))
            checked += 1
    finally:
        cs2.freeInstance()
        cs3.freeInstance()
    figures(f"CS side by side (RK4), {checked} instants: arrays vs FMI 2.0 scalars, largest "
            f"difference {worst:.1e} of the array's scale; peak contact force {contact:.3f} N")
    assert contact > 0.05


# ------------------------------------------------------------------------------------------
# 4. Directional and adjoint derivatives at a state in contact


UNKNOWNS = ["der(theta)", "der(omega)", "der(q)", "thrust", "tau_p", "x_joint"]
KNOWNS = ["theta", "omega", "q", "tau_A", "swim_speed"]  # = the first 43 states, then the inputs
H_FD = 1e-5  # the central differences' step, in each known's unit (rad, rad/s, N m, m/s)


def sizes(md, names):
    by = {v.name: v for v in md.modelVariables}
    return [by[n].shape[0] if by[n].shape else 1 for n in names]


def test_adjoint_and_directional_derivatives_agree_with_central_differences(md3, dir3, contact_state, figures):
    """Unknowns: der(theta), der(omega), der(q) (41), thrust, tau_p and x_joint (41), 86 rows;
    knowns: theta, omega, q (41), tau_A and swim_speed, 45 columns.

    The adjoint (J^T w) and directional (J v) derivatives are the same exact Jacobian: to 1e-12
    of each row's largest entry (round-off of the sums), for unit seeds and a random one.

    The differences are Richardson-extrapolated central ones, (4 D(h/2) - D(h)) / 3 with
    h = 1e-5 in every known's unit. Measured at this state, as fractions of a row's largest
    entry: the plain central difference's error is 4e4 h^2 (4e-6 at h = 1e-5, the same
    constant from h = 1e-4 to 1e-6: a smooth piece); Richardson cancels it, leaving an h^4
    term (2e-8 at h = 1e-4, so ~2e-12 at 1e-5) and the evaluations' round-off over h, about
    2e-14 / h (2e-9 at 1e-5; 2e-8 at 1e-6): 1.6e-9 is seen. The bound, 1e-7 of each row's
    largest entry, holds that with a 60-fold margin and is 40 times below the plain central
    difference's error at this h: a wrong column, a swapped array element or the derivative of
    the wrong piece of the contact law would be far above it. The differences hold on one
    smooth piece only: the test checks that no contact starts or ends (the event indicators
    keep their signs) and no clipped penalty force switches (f_contact > 0 stays so) over the
    perturbations (the two contacts are 1.4e-4 and 3.5e-4 m deep; a step of 1e-5 rad moves a
    joint by at most ~1e-6 m)."""
    vr = vrs_of(md3)
    me = model3(md3, dir3, "jacobian")
    x0 = contact_state
    n = len(x0)
    u0 = np.array([TAU_HELD, SWIM_SPEED])
    unknowns = [vr[u] for u in UNKNOWNS]
    knowns = [vr[k] for k in KNOWNS]
    n_u, n_k = sum(sizes(md3, UNKNOWNS)), sum(sizes(md3, KNOWNS))
    assert (n_u, n_k) == (2 + N + 2 + N, 2 + N + 2)
    n_outputs = 2 + N  # thrust, tau_p, x_joint, read with getFloat64
    signs = []

    def evaluate(x, u):
        me.setContinuousStates((ctypes.c_double * n)(*x), n)
        me.setFloat64([vr["tau_A"], vr["swim_speed"]], list(u))
        dx = (ctypes.c_double * n)()
        me.getContinuousStateDerivatives(dx, n)
        y = me.getFloat64([vr["thrust"], vr["tau_p"], vr["x_joint"]], n_outputs)
        z = np.array(me.getFloat64([VR_CONTACT_DEPTH], N))
        f = np.array(me.getFloat64([vr["f_contact"]], N))
        signs.append((tuple(z > 0), tuple(f > 0)))
        return np.concatenate([np.array(dx)[:2 + N], y])

    def perturbed(j, h):
        x, u = x0.copy(), u0.copy()
        if j < 2 + N:
            x[j] += h  # theta, omega, q[k]: the first 43 states, in the knowns' order
        else:
            u[j - 2 - N] += h
        return x, u

    try:
        start_me(me, vr, x0, 3)
        t0 = time.perf_counter()
        J = np.array([me.getDirectionalDerivative(unknowns, knowns, list(e), nSensitivity=n_u)
                      for e in np.eye(n_k)]).T
        JA = np.array([me.getAdjointDerivative(unknowns, knowns, list(e), nSensitivity=n_k)
                       for e in np.eye(n_u)])
        rng = np.random.default_rng(3)
        v, w = rng.standard_normal(n_k), rng.standard_normal(n_u)
        Jv = np.array(me.getDirectionalDerivative(unknowns, knowns, list(v), nSensitivity=n_u))
        JTw = np.array(me.getAdjointDerivative(unknowns, knowns, list(w), nSensitivity=n_k))
        wall_exact = time.perf_counter() - t0

        def D(j, h):
            return (evaluate(*perturbed(j, h)) - evaluate(*perturbed(j, -h))) / (2 * h)

        before = evaluate(x0, u0)
        central = np.zeros_like(J)
        richardson = np.zeros_like(J)
        for j in range(n_k):
            d_h, d_h2 = D(j, H_FD), D(j, H_FD / 2)
            central[:, j] = d_h
            richardson[:, j] = (4 * d_h2 - d_h) / 3
        after = evaluate(x0, u0)
        # The per-element dependencies, row by row: (element of the unknown, known, element).
        declared = set()
        row = 0
        for name, size in zip(UNKNOWNS, sizes(md3, UNKNOWNS)):
            nd = c_size_t()
            me.fmi3GetNumberOfVariableDependencies(me.component, fmi3ValueReference(vr[name]), byref(nd))
            m = nd.value
            e_dep, ind, e_ind = (c_size_t * m)(), (fmi3ValueReference * m)(), (c_size_t * m)()
            kinds = (fmi3DependencyKind * m)()
            me.fmi3GetVariableDependencies(me.component, fmi3ValueReference(vr[name]), e_dep, ind, e_ind, kinds, m)
            for a, b, c in zip(e_dep, ind, e_ind):
                declared.add((row + (a - 1 if size > 1 else 0), b, c))
            row += size
    finally:
        me.freeInstance()

    # The evaluations are a function of the state and inputs alone (no memory of the others).
    assert np.array_equal(before, after)
    scale = np.max(np.abs(J), axis=1)  # each row's largest entry
    zero_rows = [i for i in range(n_u) if scale[i] == 0]
    err_adjoint = np.max(np.abs(JA - J), axis=1)
    err_richardson = np.max(np.abs(richardson - J), axis=1)
    err_central = np.max(np.abs(central - J), axis=1)
    nz = scale > 0
    figures(f"Jacobian {n_u} x {n_k} at t = {T_CONTACT} s in contact "
            f"({sum(signs[0][0])} joints; {len(signs)} evaluations, exact ones {wall_exact * 1e3:.0f} ms): adjoint vs directional "
            f"{np.max(err_adjoint[nz] / scale[nz]):.1e}; Richardson (h = {H_FD:g}) "
            f"{np.max(err_richardson[nz] / scale[nz]):.1e}, central {np.max(err_central[nz] / scale[nz]):.1e} "
            f"of the row's largest entry; zero rows {zero_rows} (the fixed base joints' x); "
            f"{len(declared)} per-element dependencies")
    # The state is in contact and the differences stay on one piece of the model.
    assert any(signs[0][0]) and any(signs[0][1])
    assert all(s == signs[0] for s in signs), "a contact or a clipped force switched within +-h"
    # Adjoint = transposed directional, and both linear in the seed.
    assert np.all(err_adjoint <= 1e-12 * scale)
    assert np.all(np.abs(Jv - J @ v) <= 1e-12 * (np.abs(J) @ np.abs(v)))
    assert np.all(np.abs(JTw - J.T @ w) <= 1e-12 * (np.abs(J.T) @ np.abs(w)))
    # Both equal the differences.
    assert np.all(err_richardson <= 1e-7 * scale), np.argmax(err_richardson / np.where(nz, scale, 1))
    assert np.all(np.abs(richardson[~nz]) == 0)
    # The derivatives depend on what the model says: the torque moves der(omega) and the
    # reactive thrust, the swimming speed the film's rates; x_joint on the film angles only.
    row_of = {name: sum(sizes(md3, UNKNOWNS[:i])) for i, name in enumerate(UNKNOWNS)}
    col_of = {name: sum(sizes(md3, KNOWNS[:i])) for i, name in enumerate(KNOWNS)}
    assert J[row_of["der(omega)"], col_of["tau_A"]] > 0
    assert J[row_of["thrust"], col_of["tau_A"]] != 0
    assert np.any(J[row_of["der(q)"]:row_of["der(q)"] + N, col_of["swim_speed"]] != 0)
    assert np.all(J[row_of["x_joint"]:, col_of["theta"]:col_of["q"]] == 0)
    # Every non-zero of the Jacobian is a declared per-element dependency (element indices 1-based,
    # 0 for a scalar).
    known_at = []
    for name, size in zip(KNOWNS, sizes(md3, KNOWNS)):
        known_at += [(vr[name], k + 1 if size > 1 else 0) for k in range(size)]
    for i, j in zip(*np.nonzero(J)):
        assert (i, *known_at[j]) in declared, (i, j)


# ------------------------------------------------------------------------------------------
# 5. The servo and the hull, FMI 3.0 against FMI 2.0


def small_run(path, fmi_type, **kw):
    t0 = time.perf_counter()
    r = simulate_fmu(path, fmi_type=fmi_type, **kw)
    return r, time.perf_counter() - t0


def identical(r3, r2, names):
    assert r3.dtype.names == r2.dtype.names
    assert np.array_equal(r3["time"], r2["time"])
    for name in names:
        assert np.array_equal(r3[name], r2[name]), name


# The servo's two references: its gait, squarer (squareness, a Float64), and a gait from
# outside (reference = input, the enumeration set through fmpy's setInt64 in FMI 3.0).
SERVO_CASES = {"gait": {"squareness": 3.0, "K_P": 0.5}, "input": {"reference": 2, "K_P": 0.2}}


@pytest.mark.parametrize("case", sorted(SERVO_CASES))
def test_the_servo_gives_the_fmi2_results(fmu_path, case, figures):
    """Co-Simulation, the same library: the same numbers (asked for exactly)."""
    t = np.linspace(0.0, 1.0, 101)
    signal = np.array(list(zip(t, np.pi / 2 + 0.05 * np.sin(3 * t), 0.2 * np.cos(5 * t),
                               np.pi / 2 + 0.2 * np.sin(2 * np.pi * t))),
                      dtype=[("time", float), ("theta", float), ("omega", float), ("theta_ref_in", float)])
    kw = dict(stop_time=1.0, output_interval=0.01, input=signal, start_values=SERVO_CASES[case],
              output=["tau_A", "theta_ref"])
    r2, w2 = small_run(fmi2_file(fmu_path, "Servo"), "CoSimulation", **kw)
    r3, w3 = small_run(fmi3_file(fmu_path, "Servo"), "CoSimulation", **kw)
    figures(f"Servo CS ({case}): {len(r3)} rows, FMI 3.0 {w3:.2f} s wall, FMI 2.0 {w2:.2f} s")
    identical(r3, r2, ["tau_A", "theta_ref"])
    # The case is what it says: the reference follows the input, or the built-in gait.
    follows_input = np.max(np.abs(r3["theta_ref"][1:] - np.interp(r3["time"][1:] - 0.01, t, signal["theta_ref_in"])))
    assert (follows_input < 1e-12) == (case == "input")
    assert np.ptp(r3["theta_ref"]) > 0.3 and np.ptp(r3["tau_A"]) > 0


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_hull_gives_the_fmi2_results(fmu_path, fmi_type, figures):
    """Co-Simulation (RK4 at 1 ms) and Model Exchange (fmpy's CVode, rtol 1e-8) under a
    varying thrust: the same numbers (asked for exactly: the same calls to the same library)."""
    t = np.linspace(0.0, 20.0, 2001)
    signal = np.array(list(zip(t, 0.003 + 0.002 * np.sin(2 * np.pi * 0.5 * t))),
                      dtype=[("time", float), ("thrust", float)])
    kw = dict(stop_time=20.0, output_interval=0.05, input=signal, start_values={"U_start": 0.01},
              output=["swim_speed", "distance", "hull_drag"])
    if fmi_type == "ModelExchange":
        kw.update(solver="CVode", relative_tolerance=1e-8)
    r2, w2 = small_run(fmi2_file(fmu_path, "Hull"), fmi_type, **kw)
    r3, w3 = small_run(fmi3_file(fmu_path, "Hull"), fmi_type, **kw)
    figures(f"Hull {fmi_type}: {len(r3)} rows, FMI 3.0 {w3:.2f} s wall, FMI 2.0 {w2:.2f} s; "
            f"U(20 s) = {r3['swim_speed'][-1]:.5f} m/s")
    identical(r3, r2, ["swim_speed", "distance", "hull_drag"])
    assert r3["time"][-1] == pytest.approx(20.0)
    assert r3["swim_speed"][-1] > 0.05 and r3["distance"][-1] > 1.0


# ------------------------------------------------------------------------------------------
# 6. Misuse: Co-Simulation has no event mode


def test_co_simulation_with_event_mode_is_refused_naming_has_event_mode(md3, dir3):
    logs = []

    def log(env, status, category, message):
        logs.append((status, category.decode(), message.decode()))

    fmu = FMU3Slave(guid=md3.guid, unzipDirectory=dir3, modelIdentifier="LaminatedFin", instanceName="events")
    with pytest.raises(Exception, match="Failed to instantiate FMU"):
        fmu.instantiate(eventModeUsed=True, logMessage=log)
    assert not fmu.component
    assert len(logs) == 1
    status, category, message = logs[0]
    assert status == 3  # fmi3Error
    assert category == "logStatusError"
    assert "fmi3InstantiateCoSimulation" in message and "hasEventMode" in message
    # Without event mode the same instantiation works, and steps.
    del logs[:]
    fmu.instantiate(eventModeUsed=False, logMessage=log)
    try:
        assert fmu.component
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        assert fmu.doStep(0.0, 1e-3) == (False, False, False, pytest.approx(1e-3))
        fmu.terminate()
    finally:
        fmu.freeInstance()
    assert [entry for entry in logs if entry[0] >= 3] == []
