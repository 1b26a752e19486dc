"""Misuse of the FMU from Python, as a real importer written by other hands would do it: the
shared library through ctypes (NULL pointers, bad arguments, wrong call order) and through
fmpy's own wrappers. Every attempt must come back as fmi2Error (or a NULL instance) with a
logged message naming the function and the reason, never a crash or a NaN, and the instance
must come back after fmi2Reset or fmi2SetFMUstate."""

import ctypes
import math
from ctypes import (CFUNCTYPE, POINTER, Structure, byref, c_char_p, c_double, c_int, c_size_t,
                    c_uint, c_void_p)

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

OK, DISCARD, ERROR = 0, 2, 3
ME, CS = 0, 1

LOGGER = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)


class Callbacks(Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", c_void_p), ("freeMemory", c_void_p),
                ("stepFinished", c_void_p), ("componentEnvironment", c_void_p)]


class EventInfo(Structure):
    _fields_ = [("newDiscreteStatesNeeded", c_int), ("terminateSimulation", c_int),
                ("nominalsOfContinuousStatesChanged", c_int),
                ("valuesOfContinuousStatesChanged", c_int), ("nextEventTimeDefined", c_int),
                ("nextEventTime", c_double)]


@pytest.fixture(scope="module")
def lib(fmu_dir):
    so = ctypes.CDLL(str(fmu_dir / "binaries" / "linux64" / "LaminatedFin.so"))
    so.fmi2Instantiate.restype = c_void_p
    so.fmi2Instantiate.argtypes = [c_char_p, c_int, c_char_p, c_char_p, POINTER(Callbacks),
                                   c_int, c_int]
    so.fmi2FreeInstance.argtypes = [c_void_p]
    so.fmi2FreeInstance.restype = None
    for name in ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                 "fmi2Reset", "fmi2EnterContinuousTimeMode", "fmi2EnterEventMode", "fmi2CancelStep"]:
        getattr(so, name).argtypes = [c_void_p]
    so.fmi2SetupExperiment.argtypes = [c_void_p, c_int, c_double, c_double, c_int, c_double]
    for name in ["fmi2GetReal", "fmi2SetReal"]:
        getattr(so, name).argtypes = [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double)]
    so.fmi2GetInteger.argtypes = [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int)]
    so.fmi2DoStep.argtypes = [c_void_p, c_double, c_double, c_int]
    for name in ["fmi2GetDerivatives", "fmi2GetContinuousStates", "fmi2SetContinuousStates"]:
        getattr(so, name).argtypes = [c_void_p, POINTER(c_double), c_size_t]
    so.fmi2NewDiscreteStates.argtypes = [c_void_p, POINTER(EventInfo)]
    so.fmi2GetFMUstate.argtypes = [c_void_p, POINTER(c_void_p)]
    so.fmi2SetFMUstate.argtypes = [c_void_p, c_void_p]
    so.fmi2FreeFMUstate.argtypes = [c_void_p, POINTER(c_void_p)]
    so.fmi2DeSerializeFMUstate.argtypes = [c_void_p, c_char_p, c_size_t, POINTER(c_void_p)]
    so.fmi2GetRealStatus.argtypes = [c_void_p, c_int, POINTER(c_double)]
    so.fmi2SetTime.argtypes = [c_void_p, c_double]
    so.fmi2CompletedIntegratorStep.argtypes = [c_void_p, c_int, POINTER(c_int), POINTER(c_int)]
    return so


@pytest.fixture(scope="module")
def md(fmu_path):
    return read_model_description(fmu_path)


class Instance:
    """One instance through ctypes, with the messages its logger received."""

    def __init__(self, lib, md, kind=CS, guid=None, name=b"misuse", resources=None,
                 logger=True, functions=True):
        self.lib, self.md = lib, md
        self.messages = []
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.nx = len(md.derivatives)

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode().replace("%%", "%")))

        self._log = LOGGER(log)
        self._cb = Callbacks(self._log if logger else LOGGER(), None, None, None, None)
        self.c = lib.fmi2Instantiate(name, kind, (guid or md.guid).encode() if guid != b"" else None,
                                     resources, byref(self._cb) if functions else None, 0, 0)

    def free(self):
        if self.c:
            self.lib.fmi2FreeInstance(self.c)
            self.c = None

    def last_error(self):
        errors = [m for s, _, m in self.messages if s == ERROR]
        return errors[-1] if errors else ""

    def refused(self, status, *pieces):
        assert status == ERROR, (status, pieces)
        m = self.last_error()
        for p in pieces:
            assert p in m, (m, p)
        print("refused:", m)

    def init(self):
        assert self.lib.fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0) == OK
        assert self.lib.fmi2EnterInitializationMode(self.c) == OK
        assert self.lib.fmi2ExitInitializationMode(self.c) == OK

    def restart(self):
        assert self.lib.fmi2Reset(self.c) == OK
        self.init()

    def set(self, name, value):
        vr = (c_uint * 1)(self.vr[name])
        return self.lib.fmi2SetReal(self.c, vr, 1, (c_double * 1)(value))

    def get(self, names):
        vr = (c_uint * len(names))(*[self.vr[n] for n in names])
        out = (c_double * len(names))()
        status = self.lib.fmi2GetReal(self.c, vr, len(names), out)
        return status, list(out)

    def step(self, t, h):
        return self.lib.fmi2DoStep(self.c, t, h, 1)


@pytest.fixture
def make(lib, md):
    made = []

    def new(**kw):
        i = Instance(lib, md, **kw)
        made.append(i)
        return i

    yield new
    for i in made:
        i.free()


def test_instantiation_refuses_bad_arguments(make, fmu_dir, tmp_path):
    # The resources of another refinement than the modelDescription's GUID (m = 1).
    other = tmp_path / "resources of m2"
    other.mkdir()
    (other / "refinement.json").write_text('{"refine": 2}\n')
    for kw, piece in [
        (dict(guid="{00000000-0000-0000-0000-000000000000}"), "is the GUID of no FMU of this binary"),
        (dict(resources=other.as_uri().encode()), "the resources and the modelDescription.xml disagree"),
        (dict(kind=5), "fmuType 5 is neither"),
        (dict(name=None), "instanceName is NULL"),
        (dict(guid=b""), "fmuGUID is NULL"),
        (dict(resources=b"http://example.org/resources/"), "is not a file URI"),
        (dict(resources=b"resources"), "is not a file URI"),
    ]:
        i = make(**kw)
        assert not i.c, kw
        assert any(m.startswith("fmi2Instantiate") and piece in m for _, _, m in i.messages), (kw, i.messages)
    # No logger or no callbacks at all: refused (told on standard error).
    assert not make(logger=False).c
    assert not make(functions=False).c
    # The FMU's own resources, as fmpy passes them (Path.as_uri(): %-escaped, no trailing slash).
    own = make(resources=(fmu_dir / "resources").as_uri().encode(), name=b"own")
    assert own.c and not any(s != OK for s, _, _ in own.messages), own.messages
    # A file URI of a missing directory is fine (a warning): the GUID names the refinement.
    assert make(resources=b"file:///nonexistent/lamfin/").c


def test_null_and_freed_instances_are_refused(lib, make):
    for name in ["fmi2EnterInitializationMode", "fmi2Reset", "fmi2Terminate", "fmi2CancelStep"]:
        assert getattr(lib, name)(None) == ERROR
    assert lib.fmi2DoStep(None, 0.0, 1e-3, 1) == ERROR
    i = make()
    c = i.c
    i.free()
    assert lib.fmi2EnterInitializationMode(c) == ERROR
    lib.fmi2FreeInstance(c)  # twice: refused, not done
    lib.fmi2FreeInstance(None)


def test_arrays_value_references_and_what_may_be_set(make):
    i = make()
    i.init()
    lib = i.lib
    i.refused(lib.fmi2GetReal(i.c, None, 3, (c_double * 3)()), "fmi2GetReal", "vr is NULL (n = 3)")
    i.restart()
    i.refused(lib.fmi2SetReal(i.c, (c_uint * 1)(i.vr["tau_A"]), 1, None), "value is NULL")
    i.restart()
    i.refused(lib.fmi2GetReal(i.c, (c_uint * 1)(99999), 1, (c_double * 1)()),
              "unknown value reference 99999")
    i.restart()
    i.refused(lib.fmi2GetInteger(i.c, (c_uint * 1)(i.vr["theta"]), 1, (c_int * 1)()),
              "theta", "not of type Enumeration")
    i.restart()
    i.refused(i.set("theta", 1.0), "theta", "cannot be set")
    i.restart()
    i.refused(i.set("base_half_width", 0.02), "base_half_width", "Fixed", "StepComplete")
    i.restart()
    assert i.set("EI", 31.4 * 9.80665e-7) == OK  # tunable while stepping
    assert lib.fmi2Terminate(i.c) == OK
    i.refused(i.set("tau_A", 0.0), "fmi2SetReal", "not allowed in state Terminated")


def test_non_finite_and_out_of_range_values_are_refused_by_name(make):
    i = make()
    for name, value, why in [
        ("tau_A", math.nan, "tau_A = NaN is not finite"),
        ("tau_A", math.inf, "tau_A = inf is not finite"),
        ("EI", math.nan, "must be finite"),
        ("EI", -1.0, "must be positive"),
        ("link_length", 0.0, "must be positive"),
        ("fluid_density", -1.0, "must not be negative"),
        ("dt_internal", 0.0, "must be positive"),
        ("fin_length", 0.2, "must be in (0, 0.0979"),
        ("fin_half_thickness", 0.02, "must be in (0, 0.01) m"),
    ]:
        i.refused(i.set(name, value), "fmi2SetReal", name, why)
        assert i.lib.fmi2Reset(i.c) == OK
    # Each value within its stated range, the pair not: refused at fmi2ExitInitializationMode
    # with the range at the values set.
    assert i.lib.fmi2SetupExperiment(i.c, 0, 0.0, 0.0, 0, 0.0) == OK
    assert i.lib.fmi2EnterInitializationMode(i.c) == OK
    assert i.set("base_half_width", 0.005) == OK
    assert i.set("fin_half_thickness", 0.006) == OK
    i.refused(i.lib.fmi2ExitInitializationMode(i.c), "fmi2ExitInitializationMode",
              "fin_half_thickness", "must be in (0, 0.005) m: the fin must fit between the base joints")


def test_bad_steps_are_refused_and_the_instance_comes_back(make):
    i = make()
    i.init()
    lib = i.lib
    assert i.step(0.0, 1e-3) == OK
    state = c_void_p()
    assert lib.fmi2GetFMUstate(i.c, byref(state)) == OK
    for t, h, why in [(1e-3, 0.0, "must be positive"), (1e-3, -1e-3, "must be positive"),
                      (1e-3, math.nan, "must be positive"), (0.5, 1e-3, "differs from the FMU's time")]:
        i.refused(i.step(t, h), "fmi2DoStep", why)
        i.refused(i.step(1e-3, 1e-3), "not allowed in state Error", why)
        status, (theta,) = i.get(["theta"])
        assert status == OK and math.isfinite(theta)
        assert lib.fmi2SetFMUstate(i.c, state) == OK
        assert i.step(1e-3, 1e-3) == OK
        assert lib.fmi2SetFMUstate(i.c, state) == OK
    assert i.step(1e-3 * (1 + 1e-12), 1e-3) == OK, "rounding drift accepted"
    assert lib.fmi2FreeFMUstate(i.c, byref(state)) == OK
    i.refused(lib.fmi2SetFMUstate(i.c, None), "FMUstate is NULL")
    i.restart()
    out = c_void_p()
    i.refused(lib.fmi2DeSerializeFMUstate(i.c, b"garbage!" * 4, 32, byref(out)), "bad magic")


def test_a_blow_up_is_an_error_with_time_and_cause_never_nan(make):
    i = make()
    i.init()
    assert i.set("dt_internal", 0.05) == OK
    assert i.set("tau_A", 0.05) == OK
    t, status = 0.0, OK
    for _ in range(10):
        status = i.step(t, 0.05)
        if status != OK:
            break
        t += 0.05
    i.refused(status, "fmi2DoStep", "the simulation cannot go on", "at t = ", "closure residual")
    names = [v.name for v in i.md.modelVariables if v.type == "Real"]
    status, values = i.get(names)
    assert status == OK and all(math.isfinite(v) for v in values)
    last = c_double()
    i.refused(i.lib.fmi2GetRealStatus(i.c, 2, byref(last)), "fmi2GetRealStatus", "state Error",
              "closure residual")
    i.restart()
    assert i.step(0.0, 1e-3) == OK

    me = make(kind=ME)
    me.init()
    assert me.lib.fmi2NewDiscreteStates(me.c, byref(EventInfo())) == OK
    assert me.lib.fmi2EnterContinuousTimeMode(me.c) == OK
    x = (c_double * me.nx)()
    assert me.lib.fmi2GetContinuousStates(me.c, x, me.nx) == OK
    x[5] += 0.5
    assert me.lib.fmi2SetContinuousStates(me.c, x, me.nx) == OK
    # A state off the closed loop evaluates (an implicit integrator's trial point may be
    # anywhere), finite; accepting it is refused.
    dx = (c_double * me.nx)()
    assert me.lib.fmi2GetDerivatives(me.c, dx, me.nx) == OK
    assert all(math.isfinite(v) for v in dx)
    enter, term = c_int(0), c_int(0)
    me.refused(me.lib.fmi2CompletedIntegratorStep(me.c, 1, byref(enter), byref(term)),
               "fmi2CompletedIntegratorStep", "at t = 0", "closure", "torn")
    x[5] = math.nan
    assert me.lib.fmi2Reset(me.c) == OK
    me.init()
    assert me.lib.fmi2NewDiscreteStates(me.c, byref(EventInfo())) == OK
    assert me.lib.fmi2EnterContinuousTimeMode(me.c) == OK
    me.refused(me.lib.fmi2SetContinuousStates(me.c, x, me.nx), "x[5]", "is not finite")


def test_fmpy_sees_the_refusals_as_errors(fmu_path, fmu_dir, md):
    """fmpy, a real importer, raises on each refused call and the FMU carries on after reset."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin",
                    instanceName="misuse")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for call in [
        lambda: fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=-1e-3),
        lambda: fmu.doStep(currentCommunicationPoint=7.0, communicationStepSize=1e-3),
        lambda: fmu.setReal([vr["tau_A"]], [float("nan")]),
        lambda: fmu.setReal([vr["link_length"]], [0.004]),
        lambda: fmu.getReal([123456]),
        lambda: fmu.enterInitializationMode(),
    ]:
        with pytest.raises(FMICallException):
            call()
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert math.isfinite(fmu.getReal([vr["theta"]])[0])
    fmu.terminate()
    fmu.freeInstance()
