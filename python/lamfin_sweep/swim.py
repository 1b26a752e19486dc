"""The swimming robot: the servo, the laminated fin and a hull, three Co-Simulation FMUs wired
by an SSP's SystemStructure.ssd and stepped together at a fixed communication step, and the
figures of its steady swimming. One engine for examples/swim.py and the sweep's --swim mode.

Two masters run it, with the same algorithm and the same records: the compiled one
(target/release/lamfin-swim, the crate swim-master: it loads the FMUs' binaries through their C
API, as any tool does; `run` and the sweep's cases use it) and this module's `simulate` over
fmpy, kept as the cross-check (examples/swim.py --master python). On the same .ssp their
figures agree to the last bit (a test checks them to 1e-12).

The SSP (target/ssp/swim.ssp, packed by build_ssp from examples/swim and the FMUs of
target/fmu) holds the .ssd, the parameter set it binds (resources/swim.ssv) and the three FMUs.
build_ssp(fmi=3) packs the FMI 3.0 FMUs of target/fmu/fmi3 into target/ssp-fmi3/swim.ssp
instead: both masters run FMI 2.0 and FMI 3.0 FMUs, each as its modelDescription's fmiVersion
says (a system may mix them), and the two versions' FMUs swim to the same bits.
Everything the master uses comes from it: the components, the connections, the parameter values
(name "component.parameter"), the horizon (DefaultExperiment stopTime) and, in an annotation
(SSP 1.0 has no element for it), the step, the steadiness tolerance and the hull's mass
parameter. build_ssp(hull=...) packs a designer's own hull FMU in place of ours, its names
mapped (the input that takes the thrust, the output that is the speed, the mass parameter).

At every communication point t_k = k h the master
1. propagates every connection (reads the output, sets the input), in an order in which an
   output that depends directly on an input of its FMU (the FMU's ModelStructure says which) is
   read only after that input has been set at t_k. For the swimming robot that is: fin theta,
   omega -> servo; servo tau_A -> fin; hull swim_speed -> fin; fin thrust -> hull. A cycle of
   such dependencies (an algebraic loop, which this master does not iterate) is refused;
2. reads the recorded outputs (so the samples of t_k are consistent with the inputs of t_k;
   simulate(read="after") reads them after step 3 instead, as other masters do);
3. steps every FMU from t_k to t_k + h, each holding its inputs over the step.

Steady swimming: the mean swimming speed U over each whole stroke cycle (1/frequency, the
servo's). The run stops at the end of the first cycle after the second whose mean differs from
the previous cycle's by less than the tolerance (0.1 %) of itself, or at the last whole cycle
before t_end (then it is not steady). The figures are the means over that last cycle, from
sample a to sample b: U and T the means of samples a .. b - 1, the powers from the fin's
cumulative works W_actuator and W_thrust (states of the fin FMU), P = (W[b] - W[a]) / ((b - a) h),
the tail's excursion A = max - min of the fin's x_tail over samples a .. b - 1:

  steady_speed       mean U [m/s]
  mean_thrust        mean fin thrust T [N] (the water's push on the film along the swimming
                     direction, as in the fin sweep: the drag's and, with k_A > 0, the outer
                     water's reactive part)
  mean_power         mean actuator power P_actuator [W], from W_actuator
  efficiency         propulsive efficiency P_thrust / P_actuator [1], P_thrust (the mean of U T)
                     from W_thrust
  cost_of_transport  P_actuator / (M g mean(U)) [1]: the actuator's energy per distance
                     travelled, per unit weight of the hull's mass M (NaN for a hull that
                     names no mass)
  strouhal           A f / mean(U) [1], f the stroke frequency (NaN if U is not positive)
  t_steady           when the run became steady [s] (NaN if it did not)
  steady             1 if the run became steady before t_end, else 0
"""

import io
import json
import math
import os
import subprocess
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from . import cosim
from .cosim import GF_CM2, CaseError, _set_parameters, window
from .fmu import FmuError, FmuFile, Instance, reader, unpack

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "m": "urn:lamfin:swim-master",
}
SSD = "SystemStructure.ssd"
G = 9.80665  # m/s2, standard gravity (cost of transport)

# The components the figures need, by name in the .ssd, and the model each must be (None: any
# model: the hull may be a designer's own FMU, see build_ssp's hull=).
ROLES = {"servo": "Servo", "fin": "LaminatedFin", "hull": None}
# Outputs read at every communication point, by component. The hull's: the output connected to
# fin.swim_speed (System.speed says which), then those of HULL_RECORD that it has.
RECORD = {
    "servo": ("theta_ref",),
    # x_tail: the plate's tail (the Strouhal number's); x_joint[21]: the bag's own apex (R21 of
    # the refinement-1 fin), which the film lets lag behind it.
    "fin": ("theta", "omega", "tau_applied", "thrust", "P_thrust", "P_actuator", "W_actuator", "W_thrust",
            "x_tail", "x_joint[21]"),
}
HULL_RECORD = ("distance", "hull_drag")
# Parameters read back after initialisation: the cycle (servo frequency) and the hull (those of
# ours that it has, to say which hull the figures are of; and its mass, which the master
# annotation's hullMass names, for the cost of transport).
READ_BACK = {"servo": ("frequency",), "hull": ("M", "C_hull", "A_hull", "rho_w", "U_start")}

FIGURES = {
    "steady_speed": "m/s",
    "mean_thrust": "N",
    "mean_power": "W",
    "efficiency": "1",
    "cost_of_transport": "1",
    "strouhal": "1",
    "t_steady": "s",
    "steady": "",  # a flag, no unit
}
PLOTTED = ("steady_speed", "mean_thrust", "mean_power", "efficiency", "cost_of_transport", "t_steady")

# Names a case may use besides "component.parameter" and a plain parameter name (which sets
# that parameter in every component that has it, e.g. tau_max in the servo and the fin):
# name -> [(component, parameter, factor)].
ALIASES = {
    "EI_gfcm2": [("fin", "EI", GF_CM2)],
    "amplitude_deg": [("servo", "amplitude", math.pi / 180)],
    # One water: the hull's drag and the fin's film drag see the same density (a hull without
    # rho_w, a designer's, is left out: the alias then sets the fin's only).
    "rho_w": [("hull", "rho_w", 1.0), ("fin", "water_density", 1.0)],
    "water_density": [("hull", "rho_w", 1.0), ("fin", "water_density", 1.0)],
}

# The units of the aliases that scale their parameter (the others are in their parameter's unit).
UNITS = {"EI_gfcm2": "gf.cm2", "amplitude_deg": "deg"}

# The default swim sweep: the chapter's three films at three fin lengths about its 80 mm.
DEFAULT_AXES = {"EI_gfcm2": [3.14, 31.4, 314.0], "fin_length": [0.07, 0.08, 0.09]}

REPO = Path(__file__).resolve().parents[2]
SOURCE_DIR = REPO / "examples" / "swim"
FMU_DIR = REPO / "target" / "fmu"  # the FMI 2.0 FMUs; the FMI 3.0 ones in its folder fmi3
SSP_PATH = REPO / "target" / "ssp" / "swim.ssp"
SSP3_PATH = REPO / "target" / "ssp-fmi3" / "swim.ssp"  # build_ssp(fmi=3)'s
FMI_VERSIONS = (2, 3)
# The compiled master (cargo build --release -p swim-master); LAMFIN_SWIM_MASTER names another.
MASTER = REPO / "target" / "release" / ("lamfin-swim.exe" if os.name == "nt" else "lamfin-swim")


@dataclass(frozen=True)
class Connection:
    start: str
    output: str
    end: str
    input: str

    def __str__(self):
        return f"{self.start}.{self.output} -> {self.end}.{self.input}"


@dataclass
class Structure:
    """What the .ssd (and the parameter set it binds) says."""

    components: dict  # name -> source inside the .ssp
    connections: list  # Connection, in the file's order
    parameters: dict  # (component, parameter) -> value
    stop_time: float = 60.0
    step: float = 1e-3
    steady_tolerance: float = 1e-3
    hull_mass: str = None  # the hull's parameter holding its mass (master annotation hullMass)


def _zip(ssp):
    return zipfile.ZipFile(io.BytesIO(ssp) if isinstance(ssp, bytes) else ssp)


def _parameter_set(root, prefix, where):
    values = {}
    for p in root.findall("ssv:Parameters/ssv:Parameter", NS):
        name = prefix + p.get("name")
        component, dot, parameter = name.partition(".")
        value = next((e.get("value") for kind in ("Real", "Integer") if (e := p.find(f"ssv:{kind}", NS)) is not None),
                     None)
        if not dot or value is None:
            raise FmuError(f"{where}: parameter {name!r} is not a component.parameter with a Real or Integer value")
        values[(component, parameter)] = float(value)
    return values


def read_structure(ssp):
    """The Structure of an .ssp (a path or its bytes)."""
    with _zip(ssp) as z:
        root = ET.fromstring(z.read(SSD))
        system = root.find("ssd:System", NS)
        components = {c.get("name"): c.get("source") for c in system.findall("ssd:Elements/ssd:Component", NS)}
        connections = []
        for c in system.findall("ssd:Connections/ssd:Connection", NS):
            if c.findall("ssc:*", NS):  # a LinearTransformation or a mapping
                raise FmuError(f"{SSD}: connection {c.attrib}: transformations are not supported")
            conn = Connection(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
            if conn.start not in components or conn.end not in components:
                raise FmuError(f"{SSD}: connection {conn} joins an element that is not a component of the system")
            connections.append(conn)
        parameters = {}
        for b in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            prefix = b.get("prefix", "")
            if b.get("source") is not None:
                parameters.update(_parameter_set(ET.fromstring(z.read(b.get("source"))), prefix, b.get("source")))
            for inline in b.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
                parameters.update(_parameter_set(inline, prefix, SSD))
    structure = Structure(components, connections, parameters)
    experiment = root.find("ssd:DefaultExperiment", NS)
    if experiment is not None:
        structure.stop_time = float(experiment.get("stopTime", structure.stop_time))
        master = experiment.find("ssd:Annotations/ssc:Annotation/m:master", NS)
        if master is not None:
            structure.step = float(master.get("stepSize", structure.step))
            structure.steady_tolerance = float(master.get("steadyTolerance", structure.steady_tolerance))
            structure.hull_mass = master.get("hullMass")
    return structure


def build_ssp(source_dir=None, fmu_dir=None, out=None, hull=None, hull_thrust="thrust", hull_speed="swim_speed",
              hull_mass="M", fmi=2):
    """Pack source_dir's SystemStructure.ssd and resources/ with the FMUs its components name
    (resources/X.fmu taken from fmu_dir/X.fmu) into `out` (defaults: examples/swim, target/fmu,
    target/ssp/swim.ssp, or swim-<hull's stem>.ssp beside it with a hull). Entries are sorted
    and dated 1980-01-01, so the same inputs give the same bytes (and the sweep's cases the same
    keys).

    fmi: the FMI version of the FMUs packed by default, 2 or 3: 3 takes them from
    target/fmu/fmi3 (the same models, the same shared library, as FMI 3.0 FMUs) and packs
    target/ssp-fmi3/swim.ssp (swim-<hull's stem>.ssp beside it with a hull). fmu_dir and out,
    when given, hold.

    hull: a designer's FMI 2.0 Co-Simulation FMU for the component "hull" instead of ours. Its
    Real input hull_thrust takes the fin's thrust and its Real output hull_speed is the swimming
    speed; the packed .ssd names it as the hull's source (resources/<its file name>), lists its
    inputs, outputs and parameters (with units) as the hull's connectors, wires the two
    connections to those names, and gives the master annotation hullMass=hull_mass if the hull
    has that parameter (else none: the cost of transport is NaN). The parameter set's hull.*
    values (our hull's) are dropped: the FMU's own start values hold unless a case sets
    hull.NAME. Raises FmuError, naming what is missing and how to map it, before anything runs."""
    if fmi not in FMI_VERSIONS:
        raise ValueError(f"fmi = {fmi!r}: the FMUs are FMI 2 (target/fmu) or FMI 3 (target/fmu/fmi3)")
    source_dir = Path(source_dir or SOURCE_DIR)
    fmu_dir = Path(fmu_dir or (FMU_DIR if fmi == 2 else FMU_DIR / "fmi3"))
    ssp_path = SSP_PATH if fmi == 2 else SSP3_PATH
    out = Path(out or (ssp_path if hull is None else ssp_path.with_name(f"swim-{Path(hull).stem}.ssp")))
    structure = read_structure_file(source_dir / SSD)
    entries = {SSD: (source_dir / SSD).read_bytes()}
    for path in sorted((source_dir / "resources").rglob("*")):
        if path.is_file():
            entries[path.relative_to(source_dir).as_posix()] = path.read_bytes()
    sources = dict(structure.components)
    if hull is not None:
        hull = Path(hull)
        sources["hull"] = f"resources/{hull.name}"
        if "hull" not in structure.components:
            raise FmuError(f"{source_dir / SSD} has no component 'hull' for --hull {hull}")
        if list(sources.values()).count(sources["hull"]) > 1:
            raise FmuError(f"--hull {hull}: another component of {source_dir / SSD} is packed as {hull.name}; "
                           "rename the hull's file")
        md = _hull_description(hull, hull_thrust, hull_speed)
        mass = hull_mass if _is_parameter(md, hull_mass) else None
        entries.update(_with_hull(entries, hull.name, md, hull_thrust, hull_speed, mass))
    for name, source in sources.items():
        fmu = hull if name == "hull" and hull is not None else fmu_dir / Path(source).name
        if not fmu.exists():
            raise FileNotFoundError(f"{fmu} (component {name!r} of {source_dir / SSD}): build the FMUs first "
                                    "(cargo run --release -p fmu-build)")
        entries[source] = fmu.read_bytes()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            z.writestr(zipfile.ZipInfo(name, (1980, 1, 1, 0, 0, 0)), entries[name], zipfile.ZIP_DEFLATED)
    tmp.replace(out)
    return out


def _is_parameter(md, name):
    return any(v.name == name and v.causality == "parameter" for v in md.modelVariables)


def _hull_description(path, thrust, speed):
    """The modelDescription of a designer's hull FMU, refused (FmuError) unless it is FMI 2.0
    Co-Simulation with a Real input `thrust` and a Real output `speed`."""
    where = f"hull FMU {path}"
    if not path.is_file():
        raise FileNotFoundError(f"{where}: no such file")
    try:
        md = read_model_description(str(path))
    except Exception as e:  # not a zip, no modelDescription.xml, or one that does not validate
        raise FmuError(f"{where}: not a usable FMU ({e})") from e
    if md.fmiVersion != "2.0":
        raise FmuError(f"{where} is FMI {md.fmiVersion}; the swim master runs FMI 2.0 FMUs")
    if md.coSimulation is None:
        raise FmuError(f"{where} ({md.modelName}) does not support Co-Simulation; the swim master steps FMI 2.0 "
                       "Co-Simulation FMUs")
    problems = []
    for name, kind, role, option in ((thrust, "input", "takes the fin's thrust [N]", "--hull-thrust"),
                                     (speed, "output", "is the swimming speed [m/s] the fin swims in",
                                      "--hull-speed")):
        if not any(v.name == name and v.causality == kind and v.type == "Real" for v in md.modelVariables):
            have = [v.name for v in md.modelVariables if v.causality == kind and v.type == "Real"]
            problems.append(f"it has no Real {kind} {name!r} (the {kind} that {role}); its Real {kind}s: "
                            f"{', '.join(have) or 'none'}; name the right one with {option} NAME")
    if problems:
        raise FmuError(f"{where} ({md.modelName}): " + "; ".join(problems))
    return md


SSC = "{%s}" % NS["ssc"]
TYPES = ("Real", "Integer", "Boolean", "String")  # the connector types of an FMU's variables (SSC's names too)
for _prefix in ("ssd", "ssc", "ssv"):
    ET.register_namespace(_prefix, NS[_prefix])
ET.register_namespace("lamfin", NS["m"])


def _xml(data):
    return ET.fromstring(data, ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))


def _xml_bytes(root, comment):
    comment = comment.replace("--", "- -")
    return (b'<?xml version="1.0" encoding="UTF-8"?>\n<!-- ' + comment.encode() + b' -->\n'
            + ET.tostring(root, encoding="unicode").encode() + b"\n")


def _with_hull(entries, file_name, md, thrust, speed, mass):
    """The .ssd and parameter sets of `entries` rewritten for the designer's hull (see build_ssp)."""
    root = _xml(entries[SSD])
    system = root.find("ssd:System", NS)
    component = system.find("ssd:Elements/ssd:Component[@name='hull']", NS)
    component.set("source", f"resources/{file_name}")
    component.set("implementation", "CoSimulation")
    connectors = component.find("ssd:Connectors", NS)
    if connectors is None:
        connectors = ET.Element(f"{{{NS['ssd']}}}Connectors")
        component.insert(0, connectors)
    tail = connectors.tail
    connectors.clear()
    connectors.tail = tail
    used = set()
    for kind in ("input", "output", "parameter"):
        for v in md.modelVariables:
            if v.causality == kind:
                connector = ET.SubElement(connectors, f"{{{NS['ssd']}}}Connector", name=v.name, kind=kind)
                if v.type in TYPES:
                    typed = ET.SubElement(connector, SSC + v.type)
                    if v.type == "Real" and v.unit:
                        typed.set("unit", v.unit)
                        used.add(v.unit)
    _lines(connectors, " " * 10, " " * 8)
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        if c.get("endElement") == "hull" and c.get("endConnector") == "thrust":
            c.set("endConnector", thrust)
        if c.get("startElement") == "hull" and c.get("startConnector") == "swim_speed":
            c.set("startConnector", speed)
    units = root.find("ssd:Units", NS)
    if units is None:
        units = ET.Element(f"{{{NS['ssd']}}}Units")
        root.insert(list(root).index(system) + 1, units)
    defined = {u.get("name") for u in units.findall("ssc:Unit", NS)}
    for u in md.unitDefinitions:
        if u.name in used - defined:
            base = u.baseUnit
            exponents = {} if base is None else {k: str(getattr(base, k)) for k in ("kg", "m", "s", "A", "K", "mol",
                                                                                   "cd", "rad") if getattr(base, k)}
            if base is not None and base.factor != 1:
                exponents["factor"] = repr(base.factor)
            if base is not None and base.offset != 0:
                exponents["offset"] = repr(base.offset)
            ET.SubElement(ET.SubElement(units, SSC + "Unit", name=u.name), SSC + "BaseUnit", exponents)
    _lines(units, "    ", "  ")
    master = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/m:master", NS)
    if master is None and mass is not None:
        raise FmuError(f"{SSD} has no master annotation (urn:lamfin:swim-master) to name the hull's mass in")
    if master is not None:
        master.attrib.pop("hullMass", None)
        if mass is not None:
            master.set("hullMass", mass)
    rewritten = {}
    for b in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        prefix = b.get("prefix", "")
        for inline in b.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
            _drop_hull_parameters(inline, prefix)
        if b.get("source") is not None:
            ssv = _xml(entries[b.get("source")])
            _drop_hull_parameters(ssv, prefix)
            rewritten[b.get("source")] = _xml_bytes(ssv, f"{b.get('source')} of examples/swim without the hull.* "
                                                         f"values (packed for the hull {file_name})")
    rewritten[SSD] = _xml_bytes(root, f"examples/swim/{SSD} packed by lamfin_sweep.swim.build_ssp with the hull "
                                      f"{file_name} ({md.modelName}): hull.{thrust} takes the fin's thrust, "
                                      f"hull.{speed} is the swimming speed")
    return rewritten


def _lines(parent, indent, closing):
    """One child a line, at `indent`, before the parent's closing tag at `closing`."""
    parent.text = "\n" + indent
    for child in parent:
        child.tail = "\n" + indent
    if len(parent):
        parent[-1].tail = "\n" + closing


def _drop_hull_parameters(parameter_set, prefix):
    parameters = parameter_set.find("ssv:Parameters", NS)
    for p in parameters.findall("ssv:Parameter", NS):
        if (prefix + p.get("name")).startswith("hull."):
            parameters.remove(p)
    _lines(parameters, "    ", "  ")


def read_structure_file(ssd_path):
    """The Structure of an unpacked .ssd (its resources next to it)."""
    ssd_path = Path(ssd_path)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr(SSD, ssd_path.read_bytes())
        for path in (ssd_path.parent / "resources").glob("*.ssv"):
            z.writestr(f"resources/{path.name}", path.read_bytes())
    return read_structure(buffer.getvalue())


@dataclass(frozen=True)
class Member:
    """A component of the system: its FMU unpacked, its variables and direct feedthrough."""

    name: str
    unpacked: object  # fmu.Unpacked
    model_identifier: str
    causality: dict  # variable -> causality
    feedthrough: dict  # output -> the inputs it depends on directly (all inputs if undeclared)
    undeclared: frozenset = frozenset()  # outputs whose dependencies the ModelStructure does not declare


@dataclass(frozen=True)
class System:
    structure: Structure
    members: dict  # component name -> Member
    plan: list  # the connections in the order they are propagated
    record: dict = field(default_factory=dict)  # component -> the outputs read at every communication point
    read_back: dict = field(default_factory=dict)  # component -> the parameters read after initialisation
    speed: str = "hull.swim_speed"  # the series key of the swimming speed (the output wired to fin.swim_speed)


def _member(name, fmu_file):
    """The Member of an FMU file (FMI 2.0 or 3.0; an FMI 3.0 array by its elements, each with the
    array's dependencies)."""
    unpacked = unpack(fmu_file)
    md = read_model_description(unpacked.directory)
    if md.coSimulation is None:
        raise FmuError(f"{fmu_file.name} (component {name!r}) does not support Co-Simulation")
    variables = unpacked.variables
    causality = variables.causalities()
    inputs = {n for n, c in causality.items() if c == "input"}
    feedthrough = {n: set(inputs) for n, c in causality.items() if c == "output"}
    undeclared = set(feedthrough)
    for u in md.outputs:
        if u.dependencies is not None:
            direct = {n for v in u.dependencies if v.causality == "input" for n in variables.names(v.name)}
            for n in variables.names(u.variable.name):
                feedthrough[n] = set(direct)
                undeclared.discard(n)
    return Member(name, unpacked, md.coSimulation.modelIdentifier, causality, feedthrough, frozenset(undeclared))


def plan(connections, members):
    """The connections in propagation order: repeatedly the first one, in the file's order,
    whose output depends on no connected input that is still to be set. Raises FmuError on an
    algebraic loop."""
    connected = {(c.end, c.input) for c in connections}
    pending, done, ordered = list(connections), set(), []
    while pending:
        for c in pending:
            needs = {(c.start, i) for i in members[c.start].feedthrough[c.output]} & connected
            if needs <= done:
                break
        else:
            undeclared = [f"{c.start}.{c.output}" for c in pending if c.output in members[c.start].undeclared]
            hint = (f" ({', '.join(undeclared)}: its FMU's ModelStructure declares no dependencies, so the output "
                    "is taken to depend directly on every input of its FMU)" if undeclared else "")
            raise FmuError("algebraic loop: each of " + "; ".join(map(str, pending))
                           + " reads an output that depends on an input still to be set; this master does not iterate"
                           + hint)
        pending.remove(c)
        done.add((c.end, c.input))
        ordered.append(c)
    return ordered


def _speed_output(structure, members):
    """The hull's output that is the swimming speed: the one connected to fin.swim_speed (else,
    with that connection taken out, the hull's swim_speed)."""
    feeds = [c for c in structure.connections if (c.end, c.input) == ("fin", "swim_speed")]
    if feeds:
        if feeds[0].start != "hull":
            raise FmuError(f"connection {feeds[0]}: the fin's swim_speed must come from the hull")
        return feeds[0].output
    if members["hull"].causality.get("swim_speed") == "output":
        return "swim_speed"
    raise FmuError("no connection into fin.swim_speed, and the hull has no output 'swim_speed': "
                   "which of the hull's outputs is the swimming speed?")


def _check(structure, members):
    """Refuse a system the figures cannot come from; return (record, read_back, speed key)."""
    for role, model in ROLES.items():
        if role not in members:
            raise FmuError(f"{SSD} has no component {role!r}" + (f" (the {model} FMU)" if model else ""))
        if model is not None and members[role].model_identifier != model:
            raise FmuError(f"component {role!r} is {members[role].model_identifier}, not {model}")
    for c in structure.connections:
        if members[c.start].causality.get(c.output) != "output":
            raise FmuError(f"connection {c}: {c.start} has no output {c.output!r}")
        if members[c.end].causality.get(c.input) != "input":
            raise FmuError(f"connection {c}: {c.end} has no input {c.input!r}")
        if members[c.end].unpacked.variables.element(c.input) is not None:
            raise FmuError(f"connection {c}: {c.end}.{c.input} is an element of an FMI 3.0 array, which this master "
                           "cannot set alone")
    for (component, parameter) in structure.parameters:
        if component not in members or members[component].causality.get(parameter) != "parameter":
            raise FmuError(f"parameter set: {component}.{parameter} is not a parameter of the system")
    hull = members["hull"]
    speed = _speed_output(structure, members)
    record = {**RECORD, "hull": (speed, *(n for n in HULL_RECORD if hull.causality.get(n) == "output" and n != speed))}
    for role, names in record.items():
        for n in names:
            if members[role].causality.get(n) != "output":
                raise FmuError(f"component {role!r} ({members[role].model_identifier}) has no output {n!r}")
    mass = structure.hull_mass
    if mass is not None and hull.causality.get(mass) != "parameter":
        raise FmuError(f"the master annotation's hullMass {mass!r} is not a parameter of the hull "
                       f"({hull.model_identifier})")
    read_back = {role: tuple(n for n in names if members[role].causality.get(n) == "parameter")
                 for role, names in READ_BACK.items()}
    if mass is not None and mass not in read_back["hull"]:
        read_back["hull"] += (mass,)
    return record, read_back, f"hull.{speed}"


_SYSTEMS = {}  # sha256 -> System, one per process


def load(ssp_file):
    """The System of an .ssp given as an FmuFile (its bytes), checked; once per process."""
    key = ssp_file.sha256
    if key not in _SYSTEMS:
        try:
            structure = read_structure(ssp_file.data)
            with _zip(ssp_file.data) as z:
                members = {name: _member(name, FmuFile(Path(source).name, z.read(source)))
                           for name, source in structure.components.items()}
        except (zipfile.BadZipFile, KeyError, ET.ParseError) as e:
            raise FmuError(f"{ssp_file.name}: not a usable SSP ({e})") from e
        record, read_back, speed = _check(structure, members)
        _SYSTEMS[key] = System(structure, members, plan(structure.connections, members), record, read_back, speed)
    return _SYSTEMS[key]


def _targets(name, members):
    """[(component, parameter, factor)] that a case's name sets. Raises ValueError on a name
    that is no parameter."""
    if name in ALIASES:  # a hull without the parameter (a designer's) is left out of the alias
        targets = [(c, p, f) for c, p, f in ALIASES[name]
                   if c != "hull" or "hull" not in members or members["hull"].causality.get(p) == "parameter"]
    elif "." in name:
        component, _, parameter = name.partition(".")
        targets = [(component, parameter, 1.0)]
    else:
        targets = [(m, name, 1.0) for m in members if members[m].causality.get(name) == "parameter"]
    if not targets or any(c not in members or members[c].causality.get(p) != "parameter" for c, p, _ in targets):
        known = sorted(ALIASES) + sorted({p for m in members.values() for p, c in m.causality.items()
                                          if c == "parameter"})
        raise ValueError(f"unknown parameter {name}; known: {', '.join(known)} (or component.parameter)")
    return targets


def resolve(params, system):
    """{(component, parameter): value} of a case's names. Raises ValueError on a name that is
    no parameter, or on two names of the same parameter."""
    out, by = {}, {}
    for name, value in params.items():
        for c, p, factor in _targets(name, system.members):
            if (c, p) in by:
                raise ValueError(f"{by[(c, p)]} and {name} name the same parameter ({c}.{p}); give one of them")
            by[(c, p)] = name
            out[(c, p)] = value * factor
    return out


@dataclass
class SwimRun:
    """A coupled run: the series sampled at t_k (keys "t" and "component.output"; the swimming
    speed under `speed`, "hull.swim_speed" for our hull), the cycle means, steadiness, the
    figures and the hull's parameters as the FMU holds them (those of ours it has, and its mass)."""

    series: dict
    cycles: dict  # "t_end", "U", "thrust", "drag", "P_actuator", "P_thrust", "tail_excursion" (_cycle_means)
    steady: bool
    t_steady: float
    figures: dict
    hull: dict = field(default_factory=dict)
    frequency: float = math.nan
    bounds: list = field(default_factory=list)  # sample index where each stroke cycle starts and ends
    speed: str = "hull.swim_speed"  # the series key of the swimming speed
    mass: float = math.nan  # the hull's mass [kg] (its hullMass parameter; NaN if it names none)
    read: str = "before"  # when the samples were read (simulate's read=)


def _cycle_means(series, bounds, step, speed="hull.swim_speed"):
    """The means of each whole stroke cycle j, from sample a = bounds[j] to b = bounds[j + 1]:
    U, thrust and the hull's drag (NaN for a hull without the output hull_drag) as the mean of
    samples a .. b - 1; the actuator's and the thrust's power from the fin's works,
    (W[b] - W[a]) / ((b - a) step), which do not depend on when a master reads its samples; the
    tail's excursion peak to peak, max - min of x_tail over samples a .. b - 1."""
    drag = series.get("hull.hull_drag", np.full(len(series["t"]), math.nan))
    cycles = list(zip(bounds, bounds[1:]))
    columns = {"U": series[speed], "thrust": series["fin.thrust"], "drag": drag}
    out = {key: np.array([np.mean(v[a:b]) for a, b in cycles]) for key, v in columns.items()}
    for key, work in (("P_actuator", "fin.W_actuator"), ("P_thrust", "fin.W_thrust")):
        w = series[work]
        out[key] = np.array([(w[b] - w[a]) / ((b - a) * step) for a, b in cycles])
    x = series["fin.x_tail"]
    out["tail_excursion"] = np.array([np.max(x[a:b]) - np.min(x[a:b]) for a, b in cycles])
    out["t_end"] = np.array(bounds[1:]) * step
    return out


def _hull_mass(hull, structure):
    """The hull's mass [kg] among its read-back parameters: the one the .ssd's hullMass names,
    NaN if it names none."""
    return hull[structure.hull_mass] if structure.hull_mass is not None else math.nan


def swim_figures(last, mass, steady, t_steady, frequency):
    """The figures of the last cycle's means (a row of _cycle_means), the hull's mass [kg] (NaN:
    no cost of transport) and the stroke frequency [Hz]."""
    u, p = last["U"], last["P_actuator"]
    return {
        "steady_speed": float(u),
        "mean_thrust": float(last["thrust"]),
        "mean_power": float(p),
        "efficiency": float(last["P_thrust"] / p) if p > 0 else math.nan,
        "cost_of_transport": float(p / (mass * G * u)) if u > 0 and p > 0 and mass > 0 else math.nan,
        "strouhal": float(last["tail_excursion"] * frequency / u) if u > 0 else math.nan,
        "t_steady": t_steady if steady else math.nan,
        "steady": 1.0 if steady else 0.0,
    }


def simulate(system, params=None, t_end=None, step=None, tolerance=None, name="swim", stop_when_steady=True,
             read="before"):
    """The coupled run of `system` with the case's `params` over the parameter set's, for at
    most t_end (default: the .ssd's stopTime) at `step` (default: the .ssd's). Returns a
    SwimRun. Raises ValueError (a parameter the system cannot take, too short a horizon) or
    CaseError (an FMU refused a call; the message carries the FMU's words).

    read: when the recorded outputs are read. "before": at t_k after the connections are
    propagated and before the step, so a sample of t_k matches the inputs of t_k. "after": right
    after the step from t_k, as fmpy.ssp, the FMU container and cofmupy read them; that sample
    belongs to t_{k+1}, but an output with direct feedthrough in it is still computed from the
    inputs of t_k (sample 0 is read as with "before"). The run is the same; only what is
    sampled differs."""
    if read not in ("before", "after"):
        raise ValueError(f"read must be 'before' or 'after', not {read!r}")
    st = system.structure
    t_end = st.stop_time if t_end is None else t_end
    step = st.step if step is None else step
    tolerance = st.steady_tolerance if tolerance is None else tolerance
    values = {**st.parameters, **resolve(params or {}, system)}
    instances, slaves = {}, {}
    try:
        for comp, member in system.members.items():
            instance = instances[comp] = Instance(member.unpacked, f"{name}.{comp}", member.model_identifier)
            slave = slaves[comp] = instance.slave
            slave.setupExperiment(startTime=0.0)
            _set_parameters(slave, member.unpacked.variables,
                            {p: v for (c, p), v in values.items() if c == comp})
            slave.enterInitializationMode()
        for slave in slaves.values():
            slave.exitInitializationMode()
        vr = {comp: system.members[comp].unpacked.variables.vr for comp in system.members}
        got = {comp: dict(zip(names, slaves[comp].getReal([vr[comp](n) for n in names])))
               for comp, names in system.read_back.items()}
        frequency = got["servo"]["frequency"]
        _, last = window(t_end, frequency, step)  # whole cycles, two at least
        # Cycle j ends at sample round(j / (f h)): whole cycles even when 1/(f h) is not whole.
        ends = [round(j / (frequency * step)) for j in range(1, round(last * frequency * step) + 1)]
        variables = {comp: system.members[comp].unpacked.variables for comp in system.members}
        links = [(reader(slaves[c.start], variables[c.start], [c.output]), slaves[c.end].setReal,
                  [vr[c.end](c.input)]) for c in system.plan]
        recorders = [reader(slaves[comp], variables[comp], names) for comp, names in system.record.items()]
        columns = [f"{comp}.{n}" for comp, names in system.record.items() for n in names]
        ui = columns.index(system.speed)
        data = np.empty((last + 1, len(columns)))
        after = read == "after"
        stop, steady, previous, cycle, start = last, False, math.nan, 0, 0
        for k in range(last + 1):
            t = k * step
            for get, set_, vr_in in links:
                set_(vr_in, get())
            if k == 0 or not after:
                data[k] = [v for get in recorders for v in get()]
            if k == ends[cycle]:
                cycle += 1
                mean_u = float(np.mean(data[start:k, ui]))
                start = k
                if cycle >= 3 and abs(mean_u - previous) < tolerance * abs(mean_u):
                    steady = True
                    if stop_when_steady:
                        stop = k
                        break
                previous = mean_u
            if k < last:
                for slave in slaves.values():
                    slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                if after:
                    data[k + 1] = [v for get in recorders for v in get()]
        for slave in slaves.values():
            slave.terminate()
    except FMICallException as e:
        detail = "; ".join(f"{c}: {i.error_text()}" for c, i in instances.items() if i.error_text())
        raise CaseError(f"{e} {detail}" if detail else str(e)) from e
    finally:
        for instance in instances.values():
            instance.free()
    series = {"t": np.arange(stop + 1) * step}
    series.update({name_: data[: stop + 1, i] for i, name_ in enumerate(columns)})
    if not np.all(np.isfinite(data[: stop + 1])):
        raise CaseError("non-finite outputs")
    bounds = [0] + [e for e in ends if e <= stop]
    cycles = _cycle_means(series, bounds, step, system.speed)
    last_cycle = {key: v[-1] for key, v in cycles.items()}
    t_steady = stop * step
    mass = _hull_mass(got["hull"], st)
    return SwimRun(series, cycles, steady, t_steady, swim_figures(last_cycle, mass, steady, t_steady, frequency),
                   got["hull"], frequency, bounds, system.speed, mass, read)


def master_path(master=None):
    """The compiled master's executable: `master` if given, else $LAMFIN_SWIM_MASTER, else
    target/release/lamfin-swim. Raises FileNotFoundError, saying how to build it, if it is not
    there."""
    path = Path(master or os.environ.get("LAMFIN_SWIM_MASTER", MASTER))
    if not path.is_file():
        raise FileNotFoundError(f"{path}: the compiled swim master is not built (cargo build --release -p swim-master; "
                                "scripts/swim.sh and scripts/sweep.sh build it), or run the Python master")
    return path


def _master_env(system):
    """The compiled master's environment. A hull FMU that embeds Python (pythonfmu's) leaves the
    interpreter's symbols to the process that loads it, as a Python importer provides them: for
    a hull that is not ours, the Python library this process runs on is preloaded into the
    master (Linux, a Python built with its shared library), so that such an FMU loads there too."""
    env = dict(os.environ)
    if system.members["hull"].model_identifier == "Hull" or not sys.platform.startswith("linux"):
        return env
    if sysconfig.get_config_var("Py_ENABLE_SHARED"):
        lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("INSTSONAME") or "")
        if lib.is_file():
            env["LD_PRELOAD"] = " ".join(filter(None, [env.get("LD_PRELOAD"), str(lib)]))
    return env


def _nan(x):
    return math.nan if x is None else x


def run(system, ssp_path, params=None, t_end=None, step=None, tolerance=None, stop_when_steady=True, series=True,
        master=None):
    """The coupled run of `system` (loaded from the .ssp at `ssp_path`) by the compiled master
    (`master`, else master_path()'s), with simulate's arguments and result (a SwimRun; without
    the series when series=False).
    Raises ValueError (a case or a system the master refuses before it runs) or CaseError (an
    FMU refused a call during the run), with the master's message."""
    values = resolve(params or {}, system)
    args = [str(master_path(master)), str(ssp_path)]
    args += [f"--set={c}.{p}={v!r}" for (c, p), v in values.items()]
    for flag, value in (("--t-end", t_end), ("--step", step), ("--tolerance", tolerance)):
        if value is not None:
            args.append(f"{flag}={float(value)!r}")
    if not stop_when_steady:
        args.append("--run-to-end")
    with tempfile.TemporaryDirectory(prefix="lamfin-swim-") as tmp:
        csv_path = Path(tmp) / "series.csv"
        if series:
            args.append(f"--series={csv_path}")
        done = subprocess.run(args, capture_output=True, text=True, env=_master_env(system))
        message = done.stderr.strip().removeprefix("lamfin-swim: error: ")
        if done.returncode == 1:
            raise CaseError(message)
        if done.returncode != 0:
            raise ValueError(message or f"lamfin-swim exited with status {done.returncode}")
        out = json.loads(done.stdout)
        data = {}
        if series:
            with open(csv_path) as f:
                header = f.readline().strip().split(",")
                table = np.loadtxt(f, delimiter=",", ndmin=2)
            data = {name: table[:, i] for i, name in enumerate(header)}
    cycles = {key: np.array([_nan(x) for x in v], dtype=float) for key, v in out["cycles"].items()}
    cycles.setdefault("drag", np.full(len(cycles["U"]), math.nan))
    figures = {key: _nan(v) for key, v in out["figures"].items()}
    hull = {key: _nan(v) for key, v in out["hull"].items()}
    mass = _hull_mass(hull, system.structure)
    return SwimRun(data, cycles, out["steady"], out["t_steady"], figures, hull, out["frequency"], out["bounds"],
                   system.speed, mass, "before")


def _on_disk(ssp_file):
    """A path holding the .ssp of `ssp_file` (an FmuFile): the file it was read from, else a copy
    in the temporary directory named by its hash (a sweep's worker gets the bytes)."""
    path = Path(tempfile.gettempdir()) / f"lamfin-swim-{ssp_file.sha256[:16]}.ssp"
    if not path.is_file():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(ssp_file.data)
        tmp.replace(path)
    return path


# The sweep's engine (runner.run(..., engine=swim)): the same calls as cosim's.

def inspect(ssp_file):
    """The checked System of an .ssp file (an FmuFile)."""
    return load(ssp_file)


def check_names(names, system):
    resolve(dict.fromkeys(names, 1.0), system)


def unit(name, system):
    """The unit of a case's name: an alias's own, else its (first) parameter's in the FMU."""
    if name in UNITS:
        return UNITS[name]
    component, parameter, _ = _targets(name, system.members)[0]
    return system.members[component].unpacked.variables.unit(parameter)


def check_case(params, t_end, step, system):
    """Refuse a case whose names or horizon cannot run, before any case runs."""
    values = {**system.structure.parameters, **resolve(params, system)}
    servo = system.members["servo"].unpacked.variables
    window(t_end, values.get(("servo", "frequency"), servo.start("frequency")), step)


def failed_result(message):
    """The result of a case that did not finish (cosim's, with the swim figures)."""
    return cosim.failed_result(message, FIGURES)


def run_case(ssp_file, params, t_end, step, name="case", master=None):
    """A case on the .ssp given as bytes (an FmuFile), run by the compiled master (`master`,
    else master_path()'s): status, message and the figures."""
    try:
        result = run(load(ssp_file), _on_disk(ssp_file), params, t_end, step, series=False, master=master)
    except (ValueError, CaseError, FileNotFoundError) as e:
        return failed_result(str(e))
    return {"status": "ok", "message": "", **result.figures}


TITLE = "swimming robot (servo + fin + hull), to steady swimming or {t_end:g} s; means over the last stroke cycle"


def add_hull_options(group, set_option):
    """--hull and the options that map its names, on an argparse parser or group (examples/swim.py
    and the sweep's --swim); `set_option` is how that tool sets a hull parameter."""
    group.add_argument("--hull", metavar="FILE.fmu",
                       help="your own hull: an FMI 2.0 Co-Simulation FMU with a thrust input and a speed output, "
                            f"packed in place of Hull.fmu (its parameters: {set_option})")
    group.add_argument("--hull-thrust", metavar="NAME", help="--hull's input that takes the fin's thrust (default: thrust)")
    group.add_argument("--hull-speed", metavar="NAME",
                       help="--hull's output that is the swimming speed (default: swim_speed)")
    group.add_argument("--hull-mass", metavar="NAME",
                       help="--hull's parameter holding its mass, for the cost of transport (default: M; none: no cost "
                            "of transport)")


def pack(ssp=None, hull=None, thrust=None, speed=None, mass=None, fmi=None):
    """The .ssp a run or sweep uses: `ssp` as it is, else target/ssp/swim.ssp packed afresh from
    examples/swim and target/fmu (fmi=3: target/ssp-fmi3/swim.ssp from target/fmu/fmi3, the FMI
    3.0 FMUs; None is 2), with the designer's `hull` FMU and its names (thrust, speed, mass: None
    for the defaults) if given. Raises ValueError on options that do not go together."""
    mapping = {"--hull-thrust": thrust, "--hull-speed": speed, "--hull-mass": mass}
    if hull is None and any(v is not None for v in mapping.values()):
        raise ValueError(f"{', '.join(k for k, v in mapping.items() if v is not None)} maps the names of a --hull FMU; "
                         "give --hull FILE.fmu")
    if ssp and hull is not None:
        raise ValueError("--ssp runs a packed system as it is; --hull packs one with that hull: give one of them")
    if ssp and fmi is not None:
        raise ValueError("--ssp runs a packed system as it is; --fmi picks the FMUs to pack: give one of them")
    if ssp:
        return Path(ssp)
    fmi = 2 if fmi is None else fmi
    if hull is None:
        return build_ssp(fmi=fmi)
    names = {k: v for k, v in (("hull_thrust", thrust), ("hull_speed", speed), ("hull_mass", mass)) if v is not None}
    return build_ssp(hull=hull, fmi=fmi, **names)


@dataclass(frozen=True)
class Engine:
    """The sweep's engine for --swim (runner.run(..., engine=Engine(...))): this module's calls,
    the cases run by the compiled master at `master`, a path found where the sweep starts and
    carried to the workers with every case (a worker's copy of this package is not in the
    repository)."""

    master: str
    FIGURES = FIGURES
    inspect = staticmethod(inspect)
    check_names = staticmethod(check_names)
    unit = staticmethod(unit)
    check_case = staticmethod(check_case)
    failed_result = staticmethod(failed_result)

    def run_case(self, ssp_file, params, t_end, step, name="case"):
        return run_case(ssp_file, params, t_end, step, name, self.master)


def prepare(args):
    """The sweep's --swim: the .ssp to run (--ssp, else target/ssp/swim.ssp packed afresh from
    examples/swim and target/fmu, with --hull's FMU if given), and the horizon and step the .ssd
    gives when none is asked."""
    path = pack(args.ssp, args.hull, args.hull_thrust, args.hull_speed, args.hull_mass)
    structure = read_structure(path)
    if args.hull is not None and structure.hull_mass is None:
        print(f"lamfin_sweep: {Path(args.hull).name} has no parameter {args.hull_mass or 'M'}: "
              "cost_of_transport is NaN (--hull-mass NAME names the hull's mass)", file=sys.stderr)
    args.t_end = structure.stop_time if args.t_end is None else args.t_end
    args.step = structure.step if args.step is None else args.step
    return path
