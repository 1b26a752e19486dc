"""The FMU as the sweep sees it: its bytes (what is shipped to workers), unpacked once per
process, its variables checked by name, and instances whose log messages are kept so that a
failing call can be reported with the FMU's own words."""

import atexit
import hashlib
import shutil
import tempfile
import zipfile
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path

from fmpy import calloc, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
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


class Variables:
    """The FMU's variables by name: value reference, type, causality and unit."""

    def __init__(self, model_description):
        self._vars = {v.name: v for v in model_description.modelVariables}
        self.guid = model_description.guid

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
        return self._vars[name].type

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


class Instance:
    """A Co-Simulation instance whose log messages are collected in `messages` (of the fin FMU
    unless another model identifier is given)."""

    def __init__(self, unpacked, name, model_identifier=MODEL_IDENTIFIER):
        self.messages = []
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

    def error_text(self):
        """The FMU's warning and error messages, oldest first (status >= warning)."""
        return "; ".join(m for s, m in self.messages if s >= 1)

    def free(self):
        self.slave.freeInstance()
