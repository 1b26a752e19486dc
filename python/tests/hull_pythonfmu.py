"""A third-party hull FMU for the tests: built with pythonfmu (PyPI) in a temp folder, named
unlike ours (model SurgeBody, input F_prop, outputs u and x, parameters m, m_added, c_lin,
c_quad), so that swim --hull has to map its names.

    (m + m_added) du/dt = F_prop - c_lin u - c_quad u |u|,   dx/dt = u

integrated in do_step by RK4 substeps, F_prop held over the step. The FMU's binary is
pythonfmu's libpythonfmu-export.so: it runs the Python slave class in the interpreter of the
process that loads it (its Py* symbols are undefined and resolved against the libpython
already loaded there; this venv's pyenv 3.11.7 is built with a shared libpython3.11.so), and
imports the slave module and its own copy of pythonfmu from the FMU's resources folder. So it
loads in any Python process of this venv (the tests, a subprocess, a Dask worker), but not in a
host without Python unless libpython is preloaded into it.

pythonfmu 0.7.0 writes neither units nor output dependencies: the slave adds both to its
modelDescription (UnitDefinitions, unit= on every Real, and dependencies="" on its outputs: u
and x are states, with no direct feedthrough of F_prop). Without the dependencies a master takes
each output to depend on every input, and the swim master would refuse the fin-hull loop as an
algebraic one; `declare_dependencies=False` builds such a hull.
"""

import sys
from pathlib import Path

SOURCE = '''
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

UNITS = {"N": {"kg": "1", "m": "1", "s": "-2"}, "m/s": {"m": "1", "s": "-1"}, "m": {"m": "1"},
         "kg": {"kg": "1"}, "N.s/m": {"kg": "1", "s": "-1"}, "N.s2/m2": {"kg": "1", "m": "-1"}}


class SurgeBody(Fmi2Slave):
    """A body in surge with linear and quadratic drag."""

    author = "a third party (python/tests/hull_pythonfmu.py)"
    description = "(m + m_added) du/dt = F_prop - c_lin u - c_quad u|u|, dx/dt = u; RK4 substeps"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.F_prop = 0.0
        self.u = 0.0
        self.x = 0.0
        self.m = %(m)r
        self.m_added = %(m_added)r
        self.c_lin = %(c_lin)r
        self.c_quad = %(c_quad)r
        self.substeps = 4
        self.units = {}
        if %(with_input)r:
            self.add("F_prop", "N", causality=Fmi2Causality.input)
        self.add("u", "m/s", causality=Fmi2Causality.output)
        self.add("x", "m", causality=Fmi2Causality.output)
        for name, unit in (("m", "kg"), ("m_added", "kg"), ("c_lin", "N.s/m"), ("c_quad", "N.s2/m2")):
            self.add(name, unit, causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable)

    def add(self, name, unit, **kwargs):
        self.register_variable(Real(name, **kwargs))
        self.units[name] = unit

    def accel(self, u):
        return (self.F_prop - self.c_lin * u - self.c_quad * u * abs(u)) / (self.m + self.m_added)

    def do_step(self, current_time, step_size):
        h = step_size / self.substeps
        for _ in range(self.substeps):
            u = self.u
            k1u, k1x = self.accel(u), u
            k2u, k2x = self.accel(u + h / 2 * k1u), u + h / 2 * k1u
            k3u, k3x = self.accel(u + h / 2 * k2u), u + h / 2 * k2u
            k4u, k4x = self.accel(u + h * k3u), u + h * k3u
            self.u = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
            self.x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        return True

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        definitions = Element("UnitDefinitions")
        for name, base in UNITS.items():
            SubElement(SubElement(definitions, "Unit", name=name), "BaseUnit", base)
        root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)
        for v in root.find("ModelVariables"):
            v.find("Real").set("unit", self.units[v.get("name")])
        if %(declare_dependencies)r:
            for unknown in root.find("ModelStructure/Outputs"):
                unknown.set("dependencies", "")
        return root
'''

DEFAULTS = {"m": 0.09, "m_added": 0.01, "c_lin": 0.02, "c_quad": 0.6}


def build(directory, module="surge_body", *, with_input=True, declare_dependencies=True, **parameters):
    """Build the hull FMU in `directory` from the slave source above, written as `module`.py
    (a module name not used before in this process: pythonfmu imports the slave by it, and the
    FMU's binary finds it in sys.modules). Returns the path of SurgeBody.fmu."""
    from pythonfmu import FmuBuilder

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    script = directory / f"{module}.py"
    script.write_text(SOURCE % {"with_input": with_input, "declare_dependencies": declare_dependencies,
                                 **DEFAULTS, **parameters})
    path = sys.path[:]
    try:
        fmu = FmuBuilder.build_FMU(script, dest=directory / "SurgeBody.fmu")
    finally:
        sys.path[:] = path  # the builder leaves the script's folder on sys.path
    # The instances import the slave from the FMU's own resources, as in a process that did not build it.
    sys.modules.pop(module, None)
    return Path(fmu)
