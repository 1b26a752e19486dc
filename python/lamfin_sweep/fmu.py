"""The FMU as the sweep sees it: its bytes (what is shipped to workers), unpacked once per
process, its variables checked by name, and instances whose log messages are kept so that a
failing call can be reported with the FMU's own words.

An FMI 3.0 FMU is served as its FMI 2.0 twin: its arrays by their elements' FMI 2.0 names
(x_joint[21], from 1), its types by FMI 2.0's (Float64 is "Real", Int32 "Integer"), and its
instance (fmpy's FMU3Slave, made without event mode or early return) behind Slave3, which
answers the FMU2Slave calls the masters make."""

import atexit
import functools
import hashlib
import itertools
import shutil
import tempfile
import zipfile
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path

from fmpy import calloc, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

MODEL_IDENTIFIER = "LaminatedFin"

# Outputs the co-simulation reads at every communication point, and what each is for.
REQUIRED_OUTPUTS = {
    "theta": "the fin angle (servo feedback, amplitude, tracking error)",
    "omega": "the fin rate (servo feedback)",
    "tau_applied": "the applied torque (peak torque)",
    "P_actuator": "the actuator power (mean power)",
    "thrust": "the thrust on the body (-F_hydro_y, and with k_A > 0 the reactive part -F_reactive_y)",
}


class FmuError(Exception):
    """The FMU, or its file, cannot serve the sweep (a missing variable, a wrong kind)."""


@dataclass(frozen=True)
class FmuFile:
    """An FMU as bytes, named by its file name; `sha256` identifies it in caches."""

    name: str
    data: bytes

    @classmethod
    def read(cls, path):
        path = Path(path)
        return cls(path.name, path.read_bytes())

    @property
    def sha256(self):
        return hashlib.sha256(self.data).hexdigest()


# FMI 3.0's types under the names of their FMI 2.0 counterparts (the others keep their own).
FMI2_TYPES = {"Float64": "Real", "Int32": "Integer"}


class Variables:
    """The FMU's variables by name: value reference, type, causality and unit. An FMI 3.0 array
    is there by its elements, named as FMI 2.0 names them (x_joint[1] ... x_joint[41]; a[1,2]
    with two dimensions, row-major), each with its array's value reference and its place in the
    array (element)."""

    def __init__(self, model_description):
        self.fmi_version = model_description.fmiVersion
        self.fmi3 = self.fmi_version.startswith("3")
        self._vars = {}
        self._elements = {}  # FMI 3.0: element name -> (place among the array's values, their number)
        self._names = {}  # FMI 3.0: array name -> its elements' names
        for v in model_description.modelVariables:
            shape = getattr(v, "shape", None) if self.fmi3 else None
            if not shape:
                self._vars[v.name] = v
                continue
            size = 1
            for n in shape:
                size *= n
            names = [f"{v.name}[{','.join(map(str, at))}]"
                     for at in itertools.product(*(range(1, n + 1) for n in shape))]
            self._names[v.name] = names
            for k, name in enumerate(names):
                self._vars[name] = v
                self._elements[name] = (k, size)
        self.guid = model_description.guid  # FMI 3.0: the instantiation token

    def names(self, name):
        """The names a model description's variable `name` has here: its elements' if it is an
        FMI 3.0 array, else its own."""
        return self._names.get(name, [name])

    def causalities(self):
        """{name: causality} of every variable (an FMI 3.0 array's elements each)."""
        return {n: v.causality for n, v in self._vars.items()}

    def element(self, name):
        """(place, number of values) of an element of an FMI 3.0 array, None for a scalar."""
        return self._elements.get(name)

    def parameter_names(self):
        return [n for n, v in self._vars.items() if v.causality == "parameter"]

    def is_parameter(self, name):
        v = self._vars.get(name)
        return v is not None and v.causality == "parameter"

    def start(self, name):
        return float(self._vars[name].start)

    def vr(self, name):
        return self._vars[name].valueReference

    def type(self, name):
        """The variable's type, FMI 2.0's name for FMI 3.0's Float64 ("Real") and Int32 ("Integer")."""
        kind = self._vars[name].type
        return FMI2_TYPES.get(kind, kind) if self.fmi3 else kind

    def unit(self, name):
        """The variable's unit as the FMU declares it ("m", "N.m2"), "" if it declares none."""
        return self._vars[name].unit or ""

    def check_outputs(self, where):
        for name, use in REQUIRED_OUTPUTS.items():
            v = self._vars.get(name)
            if v is None or v.causality != "output":
                raise FmuError(
                    f"{where} has no output variable '{name}', needed for {use}; "
                    "rebuild the FMU (cargo run --release -p fmu-build) from a tree that exposes it"
                )
        if "tau_A" not in self._vars or self._vars["tau_A"].causality != "input":
            raise FmuError(f"{where} has no input variable 'tau_A' (the actuator torque)")


def inspect(fmu_file):
    """The variables of an FMU file, checked for what the sweep needs."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / fmu_file.name
        path.write_bytes(fmu_file.data)
        md = read_model_description(str(path))
    if md.coSimulation is None:
        raise FmuError(f"{fmu_file.name} does not support Co-Simulation")
    variables = Variables(md)
    variables.check_outputs(fmu_file.name)
    return variables


@dataclass(frozen=True)
class Unpacked:
    directory: str
    variables: Variables


_UNPACKED = {}  # sha256 -> Unpacked, one extraction per process


def unpack(fmu_file):
    """The FMU extracted into a directory of this process (once per FMU content)."""
    key = fmu_file.sha256
    if key not in _UNPACKED:
        directory = tempfile.mkdtemp(prefix=f"lamfin-fmu-{key[:12]}-")
        atexit.register(shutil.rmtree, directory, ignore_errors=True)
        archive = Path(directory) / fmu_file.name
        archive.write_bytes(fmu_file.data)
        with zipfile.ZipFile(archive) as z:
            z.extractall(directory)
        md = read_model_description(directory)
        _UNPACKED[key] = Unpacked(directory, Variables(md))
    return _UNPACKED[key]


class StepError(FMICallException):
    """An fmi3DoStep that returned OK but asks to terminate the simulation, or says it returned
    early though early return was not allowed."""

    def __init__(self, message):
        Exception.__init__(self, message)
        self.function, self.status = "fmi3DoStep", 0


class Slave3:
    """An FMI 3.0 Co-Simulation instance (fmpy's FMU3Slave: not visible, logging off, no event
    mode, no early return, no intermediate update) answering the FMU2Slave calls of the masters:
    setupExperiment keeps the start time for enterInitializationMode (which goes on to Step
    Mode), getReal and setReal are fmi3GetFloat64 and fmi3SetFloat64 on scalars, setInteger is
    fmi3SetInt64 on an enumeration and fmi3SetInt32 on an Int32, and a doStep that asks to
    terminate or returned early raises StepError. reader() reads elements of arrays too."""

    def __init__(self, unpacked, name, model_identifier, log):
        variables = unpacked.variables
        self._fmu = FMU3Slave(guid=variables.guid, unzipDirectory=unpacked.directory,
                              modelIdentifier=model_identifier, instanceName=name)
        self._fmu.instantiate(logMessage=log)
        self._start = 0.0
        self._enumerations = {variables.vr(n) for n in variables.parameter_names()
                              if variables.type(n) == "Enumeration"}

    def setupExperiment(self, startTime=0.0, **_):
        self._start = startTime

    def enterInitializationMode(self):
        self._fmu.enterInitializationMode(startTime=self._start)

    def exitInitializationMode(self):
        self._fmu.exitInitializationMode()

    def getReal(self, vr):
        return self._fmu.getFloat64(vr)

    def setReal(self, vr, values):
        self._fmu.setFloat64(vr, values)

    def setInteger(self, vr, values):
        for r, value in zip(vr, values):
            (self._fmu.setInt64 if r in self._enumerations else self._fmu.setInt32)([r], [value])

    def reader(self, refs):
        """A call returning the values of `refs`: (value reference, element) pairs, element None
        for a scalar, else (place, number of values) of an element of the array at that value
        reference, which is read whole, once however many of its elements are asked for."""
        vrs, picks, arrays, n = [], [], {}, 0
        for vr, element in refs:
            if element is None:
                vrs.append(vr)
                picks.append(n)
                n += 1
                continue
            place, size = element
            if vr not in arrays:
                vrs.append(vr)
                arrays[vr] = n
                n += size
            picks.append(arrays[vr] + place)
        get = self._fmu.getFloat64
        return lambda: (lambda values: [values[k] for k in picks])(get(vrs, n))

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        _, terminate, early, last = self._fmu.doStep(currentCommunicationPoint, communicationStepSize)
        if terminate:
            raise StepError(f"fmi3DoStep from t = {currentCommunicationPoint!r} s asked to terminate the simulation")
        if early:
            raise StepError(f"fmi3DoStep from t = {currentCommunicationPoint!r} s returned early, at {last!r} s, "
                            "though early return was not allowed")

    def terminate(self):
        self._fmu.terminate()

    def freeInstance(self):
        self._fmu.freeInstance()


def reader(slave, variables, names):
    """A call returning the values of the Real variables `names` of the instance `slave`:
    FMU2Slave's getReal of their value references, or Slave3's reader where one is an element of
    an FMI 3.0 array."""
    vrs = [variables.vr(n) for n in names]
    elements = [variables.element(n) for n in names]
    if all(e is None for e in elements):
        return functools.partial(slave.getReal, vrs)
    return slave.reader(list(zip(vrs, elements)))


class Instance:
    """A Co-Simulation instance whose log messages are collected in `messages` (of the fin FMU
    unless another model identifier is given): fmpy's FMU2Slave, or for an FMI 3.0 FMU a
    Slave3, which answers the same calls."""

    def __init__(self, unpacked, name, model_identifier=MODEL_IDENTIFIER):
        self.messages = []
        if unpacked.variables.fmi3:
            self.slave = Slave3(unpacked, name, model_identifier, self._log3)
            return
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        self.slave = FMU2Slave(
            guid=unpacked.variables.guid,
            unzipDirectory=unpacked.directory,
            modelIdentifier=model_identifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._callbacks)

    def _log(self, _component, _instance_name, status, _category, message):
        self.messages.append((status, message.decode("utf-8", "replace")))

    def _log3(self, _environment, status, _category, message):
        self.messages.append((status, message.decode("utf-8", "replace")))

    def error_text(self):
        """The FMU's warning and error messages, oldest first (status >= warning)."""
        return "; ".join(m for s, m in self.messages if s >= 1)

    def free(self):
        self.slave.freeInstance()
