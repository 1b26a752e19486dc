"""The swimming robot: the servo, the laminated fin and a hull, three Co-Simulation FMUs wired
by an SSP's SystemStructure.ssd and stepped together at a fixed communication step, and the
figures of its steady swimming. One engine for examples/swim.py and the sweep's --swim mode.

The SSP (target/ssp/swim.ssp, packed by build_ssp from examples/swim and the FMUs of
target/fmu) holds the .ssd, the parameter set it binds (resources/swim.ssv) and the three FMUs.
Everything the master uses comes from it: the components, the connections, the parameter values
(name "component.parameter"), the horizon (DefaultExperiment stopTime) and, in an annotation
(SSP 1.0 has no element for it), the step and the steadiness tolerance.

At every communication point t_k = k h the master
1. propagates every connection (reads the output, sets the input), in an order in which an
   output that depends directly on an input of its FMU (the FMU's ModelStructure says which) is
   read only after that input has been set at t_k. For the swimming robot that is: fin theta,
   omega -> servo; servo tau_A -> fin; hull swim_speed -> fin; fin thrust -> hull. A cycle of
   such dependencies (an algebraic loop, which this master does not iterate) is refused;
2. reads the recorded outputs (so the samples of t_k are consistent with the inputs of t_k);
3. steps every FMU from t_k to t_k + h, each holding its inputs over the step.

Steady swimming: the mean swimming speed U over each whole stroke cycle (1/frequency, the
servo's). The run stops at the end of the first cycle after the second whose mean differs from
the previous cycle's by less than the tolerance (0.1 %) of itself, or at the last whole cycle
before t_end (then it is not steady). The figures are the means over that last cycle:

  steady_speed       mean U [m/s]
  mean_thrust        mean fin thrust T [N] (the water's push on the film along the swimming
                     direction, as in the fin sweep)
  mean_power         mean actuator power P_actuator [W]
  efficiency         propulsive efficiency mean(U T) / mean(P_actuator) [1]
  cost_of_transport  mean(P_actuator) / (M g mean(U)) [1]: the actuator's energy per distance
                     travelled, per unit weight of the hull's mass M
  t_steady           when the run became steady [s] (NaN if it did not)
  steady             1 if the run became steady before t_end, else 0
"""

import io
import math
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from . import cosim
from .cosim import GF_CM2, CaseError, _set_parameters, window
from .fmu import FmuError, FmuFile, Instance, unpack

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "m": "urn:lamfin:swim-master",
}
SSD = "SystemStructure.ssd"
G = 9.80665  # m/s2, standard gravity (cost of transport)

# The components the figures need, by name in the .ssd, and the model each must be.
ROLES = {"servo": "Servo", "fin": "LaminatedFin", "hull": "Hull"}
# Outputs read at every communication point, by component.
RECORD = {
    "servo": ("theta_ref",),
    "fin": ("theta", "omega", "tau_applied", "thrust", "P_thrust", "P_actuator"),
    "hull": ("swim_speed", "distance", "hull_drag"),
}
# Parameters read back after initialisation: the cycle (servo frequency) and the hull (its mass
# for the cost of transport; the rest says which hull the figures are of).
READ_BACK = {"servo": ("frequency",), "hull": ("M", "C_hull", "A_hull", "rho_w", "U_start")}

FIGURES = {
    "steady_speed": "m/s",
    "mean_thrust": "N",
    "mean_power": "W",
    "efficiency": "1",
    "cost_of_transport": "1",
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
    # One water: the hull's drag and the fin's film drag see the same density.
    "rho_w": [("hull", "rho_w", 1.0), ("fin", "water_density", 1.0)],
    "water_density": [("hull", "rho_w", 1.0), ("fin", "water_density", 1.0)],
}

# The units of the aliases that scale their parameter (the others are in their parameter's unit).
UNITS = {"EI_gfcm2": "gf.cm2", "amplitude_deg": "deg"}

# The default swim sweep: the chapter's three films at three fin lengths about its 80 mm.
DEFAULT_AXES = {"EI_gfcm2": [3.14, 31.4, 314.0], "fin_length": [0.07, 0.08, 0.09]}

REPO = Path(__file__).resolve().parents[2]
SOURCE_DIR = REPO / "examples" / "swim"
FMU_DIR = REPO / "target" / "fmu"
SSP_PATH = REPO / "target" / "ssp" / "swim.ssp"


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
    return structure


def build_ssp(source_dir=SOURCE_DIR, fmu_dir=FMU_DIR, out=SSP_PATH):
    """Pack source_dir's SystemStructure.ssd and resources/ with the FMUs its components name
    (resources/X.fmu taken from fmu_dir/X.fmu) into `out`. Entries are sorted and dated
    1980-01-01, so the same inputs give the same bytes (and the sweep's cases the same keys)."""
    source_dir, fmu_dir, out = Path(source_dir), Path(fmu_dir), Path(out)
    structure = read_structure_file(source_dir / SSD)
    entries = {SSD: (source_dir / SSD).read_bytes()}
    for path in sorted((source_dir / "resources").rglob("*")):
        if path.is_file():
            entries[path.relative_to(source_dir).as_posix()] = path.read_bytes()
    for name, source in structure.components.items():
        fmu = fmu_dir / Path(source).name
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


@dataclass(frozen=True)
class System:
    structure: Structure
    members: dict  # component name -> Member
    plan: list  # the connections in the order they are propagated


def _member(name, fmu_file):
    unpacked = unpack(fmu_file)
    md = read_model_description(unpacked.directory)
    if md.coSimulation is None:
        raise FmuError(f"{fmu_file.name} (component {name!r}) does not support Co-Simulation")
    causality = {v.name: v.causality for v in md.modelVariables}
    inputs = {n for n, c in causality.items() if c == "input"}
    feedthrough = {n: set(inputs) for n, c in causality.items() if c == "output"}
    for u in md.outputs:
        if u.dependencies is not None:
            feedthrough[u.variable.name] = {v.name for v in u.dependencies if v.causality == "input"}
    return Member(name, unpacked, md.coSimulation.modelIdentifier, causality, feedthrough)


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
            raise FmuError("algebraic loop: each of " + "; ".join(map(str, pending))
                           + " reads an output that depends on an input still to be set; this master does not iterate")
        pending.remove(c)
        done.add((c.end, c.input))
        ordered.append(c)
    return ordered


def _check(structure, members):
    for role, model in ROLES.items():
        if role not in members:
            raise FmuError(f"{SSD} has no component {role!r} (the {model} FMU)")
        if members[role].model_identifier != model:
            raise FmuError(f"component {role!r} is {members[role].model_identifier}, not {model}")
    for c in structure.connections:
        if members[c.start].causality.get(c.output) != "output":
            raise FmuError(f"connection {c}: {c.start} has no output {c.output!r}")
        if members[c.end].causality.get(c.input) != "input":
            raise FmuError(f"connection {c}: {c.end} has no input {c.input!r}")
    for (component, parameter) in structure.parameters:
        if component not in members or members[component].causality.get(parameter) != "parameter":
            raise FmuError(f"parameter set: {component}.{parameter} is not a parameter of the system")
    for role, names in RECORD.items():
        for n in names:
            if members[role].causality.get(n) != "output":
                raise FmuError(f"component {role!r} ({members[role].model_identifier}) has no output {n!r}")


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
        _check(structure, members)
        _SYSTEMS[key] = System(structure, members, plan(structure.connections, members))
    return _SYSTEMS[key]


def _targets(name, members):
    """[(component, parameter, factor)] that a case's name sets. Raises ValueError on a name
    that is no parameter."""
    if name in ALIASES:
        targets = ALIASES[name]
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
    """A coupled run: the series sampled at t_k (keys "t" and "component.output"), the
    cycle means, steadiness, the figures and the hull's parameters as the FMU holds them."""

    series: dict
    cycles: dict  # "t_end", "U", "thrust", "drag", "P_actuator", "P_thrust": one mean per whole cycle
    steady: bool
    t_steady: float
    figures: dict
    hull: dict = field(default_factory=dict)
    frequency: float = math.nan
    bounds: list = field(default_factory=list)  # sample index where each stroke cycle starts and ends


def _cycle_means(series, bounds, step):
    """The mean of each whole stroke cycle j, over samples bounds[j] .. bounds[j + 1] - 1."""
    columns = {"U": series["hull.swim_speed"], "thrust": series["fin.thrust"], "P_actuator": series["fin.P_actuator"],
               "P_thrust": series["fin.P_thrust"], "drag": series["hull.hull_drag"]}
    out = {key: np.array([np.mean(v[a:b]) for a, b in zip(bounds, bounds[1:])]) for key, v in columns.items()}
    out["t_end"] = np.array(bounds[1:]) * step
    return out


def swim_figures(last, hull, steady, t_steady):
    """The figures of the last cycle's means (a row of _cycle_means)."""
    u, p = last["U"], last["P_actuator"]
    return {
        "steady_speed": float(u),
        "mean_thrust": float(last["thrust"]),
        "mean_power": float(p),
        "efficiency": float(last["P_thrust"] / p) if p > 0 else math.nan,
        "cost_of_transport": float(p / (hull["M"] * G * u)) if u > 0 and p > 0 else math.nan,
        "t_steady": t_steady if steady else math.nan,
        "steady": 1.0 if steady else 0.0,
    }


def simulate(system, params=None, t_end=None, step=None, tolerance=None, name="swim", stop_when_steady=True):
    """The coupled run of `system` with the case's `params` over the parameter set's, for at
    most t_end (default: the .ssd's stopTime) at `step` (default: the .ssd's). Returns a
    SwimRun. Raises ValueError (a parameter the system cannot take, too short a horizon) or
    CaseError (an FMU refused a call; the message carries the FMU's words)."""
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
        read = {comp: dict(zip(names, slaves[comp].getReal([vr[comp](n) for n in names])))
                for comp, names in READ_BACK.items()}
        frequency = read["servo"]["frequency"]
        _, last = window(t_end, frequency, step)  # whole cycles, two at least
        # Cycle j ends at sample round(j / (f h)): whole cycles even when 1/(f h) is not whole.
        ends = [round(j / (frequency * step)) for j in range(1, round(last * frequency * step) + 1)]
        links = [(slaves[c.start].getReal, [vr[c.start](c.output)], slaves[c.end].setReal, [vr[c.end](c.input)])
                 for c in system.plan]
        recorders = [(slaves[comp].getReal, [vr[comp](n) for n in names]) for comp, names in RECORD.items()]
        columns = [f"{comp}.{n}" for comp, names in RECORD.items() for n in names]
        ui = columns.index("hull.swim_speed")
        data = np.empty((last + 1, len(columns)))
        stop, steady, previous, cycle, start = last, False, math.nan, 0, 0
        for k in range(last + 1):
            t = k * step
            for get, vr_out, set_, vr_in in links:
                set_(vr_in, get(vr_out))
            data[k] = [v for get, vrs in recorders for v in get(vrs)]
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
    cycles = _cycle_means(series, bounds, step)
    last_cycle = {key: v[-1] for key, v in cycles.items()}
    t_steady = stop * step
    return SwimRun(series, cycles, steady, t_steady, swim_figures(last_cycle, read["hull"], steady, t_steady),
                   read["hull"], frequency, bounds)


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


def run_case(ssp_file, params, t_end, step, name="case"):
    """A case on the .ssp given as bytes (an FmuFile): status, message and the figures."""
    try:
        result = simulate(load(ssp_file), params, t_end, step, name=name)
    except (ValueError, CaseError) as e:
        return failed_result(str(e))
    return {"status": "ok", "message": "", **result.figures}


TITLE = "swimming robot (servo + fin + hull), to steady swimming or {t_end:g} s; means over the last stroke cycle"


def prepare(args):
    """The sweep's --swim: the .ssp to run (--ssp, else target/ssp/swim.ssp packed afresh from
    examples/swim and target/fmu), and the horizon and step the .ssd gives when none is asked."""
    path = Path(args.ssp) if args.ssp else build_ssp()
    structure = read_structure(path)
    args.t_end = structure.stop_time if args.t_end is None else args.t_end
    args.step = structure.step if args.step is None else args.step
    return path
