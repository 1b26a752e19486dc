"""The swimming robot (lamfin_sweep.swim, examples/swim): the .ssd is valid SSP 1.0 and the
master propagates exactly its connections, in feedthrough order; the hull alone follows the
closed form; the coupled run from rest becomes steady with figures that agree with each other
(thrust against hull drag, momentum, efficiency, power, Strouhal number); the powers come from
the fin's works, the same whether the master reads before or after the step; the parameter set's
fin has the outer water's reactive force (k_A = 1), and a --swim sweep of k_A swims the drag-only
fin (k_A = 0) several times slower; the FMI 3.0 FMUs (target/fmu/fmi3, packed by --fmi 3) swim
as the FMI 2.0 ones to the bit through both masters; the example script and a two-case --swim
sweep (serial, command line, on a LocalCluster and through a scheduler) run; a
designer's hull (a pythonfmu FMU named unlike ours, hull_pythonfmu.py) is packed with its names
mapped, swims to its own thrust-drag balance in the script and in a --swim --hull sweep, and a
hull that lacks what the master needs is refused by name."""

import importlib.util
import math
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import hull_pythonfmu
from conftest import ROOT
from lamfin_sweep import cosim, swim
from lamfin_sweep.cli import main
from lamfin_sweep.design import grid
from lamfin_sweep.fmu import FmuError, FmuFile, Instance, unpack
from lamfin_sweep.runner import Sweep, run

SOURCE = ROOT / "examples" / "swim"
SCHEMA = Path(__import__("fmpy").__file__).parent / "ssp" / "schema"

# The wiring of issue 12, in the order the master must propagate it at every step.
EXPECTED_PLAN = [
    "fin.theta -> servo.theta",
    "fin.omega -> servo.omega",
    "servo.tau_A -> fin.tau_A",
    "hull.swim_speed -> fin.swim_speed",
    "fin.thrust -> hull.thrust",
]


@pytest.fixture(scope="session")
def fmu_dir(fmu_path):
    """The folder of the built FMUs: the fin's (built if missing), the servo's and the hull's."""
    missing = [n for n in ("Servo.fmu", "Hull.fmu") if not (fmu_path.parent / n).exists()]
    if missing:
        pytest.fail(f"{', '.join(missing)} missing from {fmu_path.parent}: build them (cargo run --release -p fmu-build)")
    return fmu_path.parent


@pytest.fixture(scope="session")
def ssp_path(fmu_dir, tmp_path_factory):
    return swim.build_ssp(SOURCE, fmu_dir, tmp_path_factory.mktemp("ssp") / "swim.ssp")


@pytest.fixture(scope="session")
def system(ssp_path):
    return swim.load(FmuFile.read(ssp_path))


@pytest.fixture(scope="session")
def steady_run(system, ssp_path):
    """The parameter set's robot from rest, until steady (or the .ssd's stopTime), stepped by the
    compiled master (target/release/lamfin-swim)."""
    return swim.run(system, ssp_path)


@pytest.mark.parametrize("k_a", [1.0, 0.0])
def test_the_compiled_master_equals_the_python_master(system, ssp_path, k_a):
    """The same system, case and horizon through both masters, to steady swimming (a light hull
    gets there in seconds), with the reactive force and without: the same samples, cycle means
    and figures; the Strouhal number and the tail's excursion to the bit."""
    params = {"M": 0.1, "k_A": k_a}
    compiled = swim.run(system, ssp_path, params)
    python = swim.simulate(system, params, name="cross")
    assert compiled.steady and python.steady and compiled.t_steady == python.t_steady
    assert compiled.bounds == python.bounds and compiled.hull == python.hull
    assert sorted(compiled.series) == sorted(python.series)
    for key, v in python.series.items():
        assert np.array_equal(compiled.series[key], v), key
    for key, v in python.cycles.items():
        np.testing.assert_allclose(compiled.cycles[key], v, rtol=1e-12, atol=0, equal_nan=True, err_msg=key)
    for key, v in python.figures.items():
        got = compiled.figures[key]
        assert (math.isnan(got) and math.isnan(v)) or abs(got - v) <= 1e-9 * abs(v), (key, got, v)
    assert compiled.figures["strouhal"] == python.figures["strouhal"] > 0
    assert np.array_equal(compiled.cycles["tail_excursion"], python.cycles["tail_excursion"])
    u = compiled.figures["steady_speed"]
    print(f"M = 0.1 kg, k_A = {k_a:g}: steady after {compiled.t_steady:g} s at U = {u * 1e3:.6f} mm/s, "
          f"St = {compiled.figures['strouhal']:.6f} by both masters "
          f"(relative difference of U {abs(u - python.figures['steady_speed']) / u:.1e})")


def test_the_fmi3_fmus_swim_as_the_fmi2_ones_through_both_masters(system, fmu_dir, tmp_path, monkeypatch):
    """The same models as FMI 3.0 FMUs (the same shared library), packed as examples/swim.py
    --fmi 3 packs them, over the shortest horizon here (1 s): the Python master on each version
    once, and the compiled master on FMI 3.0. The runs must agree to the bit, every sample, cycle
    mean and figure (x_joint[21], an element of an FMI 3.0 array, included): nothing in the
    physics or in the masters' arithmetic differs between the versions, only the calls' names."""
    missing = [m for m in ("Servo", "LaminatedFin", "Hull") if not (fmu_dir / "fmi3" / f"{m}.fmu").exists()]
    if missing:
        pytest.fail(f"{', '.join(missing)}.fmu missing from {fmu_dir / 'fmi3'}: build them (cargo run --release -p "
                    "fmu-build)")
    monkeypatch.setattr(swim, "FMU_DIR", fmu_dir)
    monkeypatch.setattr(swim, "SSP3_PATH", tmp_path / "ssp-fmi3" / "swim.ssp")
    args = load_example().parser().parse_args(["--fmi", "3"])
    ssp3 = swim.pack(args.ssp, args.hull, args.hull_thrust, args.hull_speed, args.hull_mass, args.fmi)
    assert ssp3 == tmp_path / "ssp-fmi3" / "swim.ssp"
    with pytest.raises(ValueError, match="--fmi picks the FMUs to pack"):
        swim.pack(ssp3, fmi=3)
    system3 = swim.load(FmuFile.read(ssp3))
    assert all(m.unpacked.variables.fmi_version == "3.0" for m in system3.members.values())
    assert [str(c) for c in system3.plan] == EXPECTED_PLAN
    assert (system3.record, system3.read_back, system3.speed) == (system.record, system.read_back, system.speed)
    python2 = swim.simulate(system, t_end=1.0, name="fmi2")
    python3 = swim.simulate(system3, t_end=1.0, name="fmi3")
    compiled3 = swim.run(system3, ssp3, t_end=1.0)
    u2 = python2.figures["steady_speed"]
    print(f"1 s from rest: last-cycle speed {u2!r} m/s (FMI 2.0, Python master), {python3.figures['steady_speed']!r} "
          f"(FMI 3.0, Python master), {compiled3.figures['steady_speed']!r} (FMI 3.0, compiled master)")
    assert u2 > 0.05 and python3.figures["steady_speed"] == u2 == compiled3.figures["steady_speed"]
    for run_ in (python3, compiled3):
        assert sorted(run_.series) == sorted(python2.series) and run_.bounds == python2.bounds
        for key, v in python2.series.items():
            assert np.array_equal(run_.series[key], v), key
        for key, v in python2.cycles.items():
            assert np.array_equal(run_.cycles[key], v, equal_nan=True), key
        assert run_.hull == python2.hull
    assert python3.figures == python2.figures
    assert "fin.x_joint[21]" in python3.series and np.ptp(python3.series["fin.x_joint[21]"]) > 0


def variant(tmp_path, fmu_dir, old, new):
    """An .ssp whose .ssd has `old` replaced by `new` (once)."""
    source = tmp_path / "source"
    shutil.copytree(SOURCE, source)
    ssd = source / "SystemStructure.ssd"
    text = ssd.read_text()
    assert text.count(old) == 1
    ssd.write_text(text.replace(old, new))
    return swim.build_ssp(source, fmu_dir, tmp_path / "variant.ssp")


def test_the_ssd_and_its_parameter_set_are_valid_ssp_1_0(ssp_path, fmu_dir):
    from lxml import etree
    from fmpy.ssp.ssd import read_ssd

    for path, xsd in ((SOURCE / "SystemStructure.ssd", "SystemStructureDescription.xsd"),
                      (SOURCE / "resources" / "swim.ssv", "SystemStructureParameterValues.xsd")):
        schema = etree.XMLSchema(file=str(SCHEMA / xsd))
        assert schema.validate(etree.parse(str(path))), f"{path.name}: {schema.error_log}"
    ssd = read_ssd(str(ssp_path))  # fmpy's reader, which validates too and reads the bound .ssv
    theirs = {f"{c.startElement}.{c.startConnector} -> {c.endElement}.{c.endConnector}" for c in ssd.system.connections}
    assert theirs == set(EXPECTED_PLAN)
    (binding,) = ssd.system.parameterBindings
    (parameter_set,) = binding.parameterValues
    ours = swim.read_structure(ssp_path).parameters
    assert {p.name: float(p.value) for p in parameter_set.parameters} == {f"{c}.{n}": v for (c, n), v in ours.items()}
    assert ours[("fin", "EI")] == pytest.approx(31.4 * cosim.GF_CM2, rel=1e-12)
    assert ours[("fin", "k_A")] == 1.0  # the outer water's reactive force at the theory's own added mass
    # Packed again from the same FMUs, the same bytes: the sweep's case keys (which hash them) hold.
    assert swim.build_ssp(SOURCE, fmu_dir, ssp_path.with_name("again.ssp")).read_bytes() == ssp_path.read_bytes()


def test_the_master_propagates_the_ssd_connections_in_feedthrough_order(system, ssp_path):
    root = ET.fromstring(__import__("zipfile").ZipFile(ssp_path).read("SystemStructure.ssd"))
    in_file = [f"{c.get('startElement')}.{c.get('startConnector')} -> {c.get('endElement')}.{c.get('endConnector')}"
               for c in root.iter("{http://ssp-standard.org/SSP1/SystemStructureDescription}Connection")]
    plan = [str(c) for c in system.plan]
    assert sorted(plan) == sorted(in_file)
    assert plan == EXPECTED_PLAN


def test_the_order_comes_from_the_feedthrough_not_from_the_file(tmp_path, fmu_dir):
    """The connections written in reverse: the servo's torque is still read after its inputs
    are set, and the fin's thrust after its swimming speed and its torque (the reactive part of
    the thrust depends on the fin's angular acceleration)."""
    ssd = (SOURCE / "SystemStructure.ssd").read_text()
    lines = [line for line in ssd.splitlines() if "<ssd:Connection " in line]
    block = "\n".join(lines)
    reversed_ssp = variant(tmp_path, fmu_dir, block, "\n".join(reversed(lines)))
    plan = [str(c) for c in swim.load(FmuFile.read(reversed_ssp)).plan]
    assert plan == ["hull.swim_speed -> fin.swim_speed", "fin.omega -> servo.omega", "fin.theta -> servo.theta",
                    "servo.tau_A -> fin.tau_A", "fin.thrust -> hull.thrust"]


def test_a_connection_taken_out_of_the_ssd_is_not_made(tmp_path, fmu_dir, system):
    cut = variant(tmp_path, fmu_dir, '<ssd:Connection startElement="hull" startConnector="swim_speed" '
                  'endElement="fin" endConnector="swim_speed"/>', "")
    without = swim.load(FmuFile.read(cut))
    assert "hull.swim_speed -> fin.swim_speed" not in [str(c) for c in without.plan]
    still = swim.simulate(without, t_end=1.5, stop_when_steady=False)
    coupled = swim.simulate(system, t_end=1.5, stop_when_steady=False)
    assert still.series["hull.swim_speed"][-1] > 0.005 and coupled.series["hull.swim_speed"][-1] > 0.005
    assert np.all(still.series["fin.P_thrust"] == 0)  # the fin never saw the hull's speed
    assert np.all(coupled.series["fin.P_thrust"][1:] != 0)


def test_without_the_flow_the_fin_moves_as_under_the_sweeps_servo(tmp_path, fmu_dir, fmu_path):
    """The Servo FMU, read after its inputs are set, is the chapter's ZOH servo of cosim (with the
    parameter set's k_A = 1, whose added inertia drives the servo into its torque limit)."""
    cut = variant(tmp_path, fmu_dir, '<ssd:Connection startElement="hull" startConnector="swim_speed" '
                  'endElement="fin" endConnector="swim_speed"/>', "")
    system = swim.load(FmuFile.read(cut))
    k_a = system.structure.parameters[("fin", "k_A")]
    r = swim.simulate(system, t_end=1.0, stop_when_steady=False)
    s = cosim.servo_run(unpack(FmuFile.read(fmu_path)), {"EI_gfcm2": 31.4, "fin_length": 0.08, "k_A": k_a}, 1.0,
                        1e-3, ["P_actuator"])
    assert k_a == 1.0 and np.mean(s["saturated"]) > 0.5
    assert np.max(np.abs(r.series["fin.theta"] - s["theta"])) < 1e-12
    assert np.max(np.abs(r.series["servo.theta_ref"] - s["theta_d"])) < 1e-12
    assert np.max(np.abs(r.series["fin.P_actuator"] - s["P_actuator"])) < 1e-12


def test_an_algebraic_loop_is_refused(tmp_path, fmu_dir):
    looped = variant(tmp_path, fmu_dir, 'startElement="fin" startConnector="theta"',
                     'startElement="fin" startConnector="tau_applied"')
    with pytest.raises(FmuError, match="algebraic loop: .*servo.tau_A -> fin.tau_A"):
        swim.load(FmuFile.read(looped))


def test_the_hull_alone_follows_the_closed_form(fmu_dir):
    """Constant thrust T from rest: U = sqrt(T/k) tanh(t sqrt(T k) / M), k = 1/2 rho C A, and
    distance = (M/k) ln cosh(t sqrt(T k) / M)."""
    unpacked = unpack(FmuFile.read(fmu_dir / "Hull.fmu"))
    v = unpacked.variables
    hull = Instance(unpacked, "hull", "Hull")
    m, c, a, rho, thrust, h = 0.5, 0.4, 0.003, 1020.0, 3e-3, 1e-3
    try:
        s = hull.slave
        s.setupExperiment(startTime=0.0)
        s.setReal([v.vr(n) for n in ("M", "C_hull", "A_hull", "rho_w")], [m, c, a, rho])
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.setReal([v.vr("thrust")], [thrust])
        n = 20000
        u, x = np.empty(n + 1), np.empty(n + 1)
        for k in range(n + 1):
            u[k], x[k] = s.getReal([v.vr("swim_speed"), v.vr("distance")])
            if k < n:
                s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    finally:
        hull.free()
    k_drag = 0.5 * rho * c * a
    t = np.arange(n + 1) * h
    arg = t * math.sqrt(thrust * k_drag) / m
    u_exact = math.sqrt(thrust / k_drag) * np.tanh(arg)
    x_exact = m / k_drag * np.log(np.cosh(arg))
    assert u[0] == 0 and x[0] == 0
    assert np.max(np.abs(u - u_exact)) < 1e-9 * u_exact[-1]
    assert np.max(np.abs(x - x_exact)) < 1e-9 * x_exact[-1]
    assert u_exact[-1] > 0.9 * math.sqrt(thrust / k_drag)  # the run reaches the terminal speed's range


def test_the_coupled_run_becomes_steady_with_consistent_figures(steady_run):
    r, f = steady_run, steady_run.figures
    s, c = r.series, r.cycles
    u = s["hull.swim_speed"]
    print({k: round(v, 6) for k, v in f.items()}, f"{len(c['U'])} cycles")
    # From rest, the cycle-mean speed rises every cycle until it settles.
    assert u[0] == 0 == r.hull["U_start"]
    assert np.all(np.diff(c["U"]) > 0)
    assert r.steady and f["steady"] == 1.0 and f["t_steady"] == r.t_steady == c["t_end"][-1]
    # The parameter set's fin has the reactive force (k_A = 1): some 0.27 m/s, against 0.059 m/s drag-only.
    assert 0.25 < f["steady_speed"] < 0.30 and 0.3 < f["efficiency"]
    assert abs(c["U"][-1] - c["U"][-2]) < 1e-3 * c["U"][-1]  # steady at the last cycle,
    assert abs(c["U"][-2] - c["U"][-3]) >= 1e-3 * c["U"][-2]  # and not at the one before
    # The figures are the last cycle's means.
    window = slice(r.bounds[-2], r.bounds[-1])
    assert r.bounds[-1] == len(u) - 1 and r.bounds[-1] - r.bounds[-2] == round(1 / (r.frequency * 1e-3))
    assert f["steady_speed"] == pytest.approx(np.mean(u[window]), rel=1e-12)
    assert f["mean_thrust"] == pytest.approx(np.mean(s["fin.thrust"][window]), rel=1e-12)
    # The powers from the fin's works over the cycle, which start at 0.
    a, b = window.start, window.stop
    assert s["fin.W_actuator"][0] == 0 == s["fin.W_thrust"][0]
    p_thrust = (s["fin.W_thrust"][b] - s["fin.W_thrust"][a]) / ((b - a) * 1e-3)
    assert f["mean_power"] == pytest.approx((s["fin.W_actuator"][b] - s["fin.W_actuator"][a]) / ((b - a) * 1e-3),
                                            rel=1e-12)
    assert c["P_actuator"][-1] == f["mean_power"] and c["P_thrust"][-1] == p_thrust
    # The fin's useful power is the hull's speed times the fin's thrust at every sample.
    assert np.allclose(s["fin.P_thrust"], u * s["fin.thrust"], rtol=1e-12, atol=1e-15)
    # Steady: the mean thrust balances the hull's drag within 3 %; the rest is the hull's
    # momentum gain over the cycle, M (U_end - U_start) / cycle, to 1 % of the thrust.
    # (the hull's law, computed here, not read from the FMU)
    h = r.hull
    drag = 0.5 * h["rho_w"] * h["C_hull"] * h["A_hull"] * u[window] * np.abs(u[window])
    assert abs(f["mean_thrust"] - np.mean(drag)) < 0.03 * f["mean_thrust"]
    momentum = r.hull["M"] * (u[-1] - u[window.start]) * r.frequency
    assert f["mean_thrust"] - np.mean(drag) == pytest.approx(momentum, abs=0.01 * f["mean_thrust"])
    # Power and efficiency.
    assert 0 < f["efficiency"] < 1
    assert f["efficiency"] == pytest.approx(p_thrust / f["mean_power"], rel=1e-12)
    assert f["cost_of_transport"] == pytest.approx(f["mean_power"] / (r.hull["M"] * swim.G * f["steady_speed"]),
                                                   rel=1e-12)
    assert s["hull.distance"][-1] == pytest.approx(np.sum(u[:-1]) * 1e-3, rel=2e-3)
    # The Strouhal number: the tail's excursion peak to peak over the cycle's samples, times the
    # frequency, over the mean speed.
    tail = s["fin.x_tail"][window]
    assert c["tail_excursion"][-1] == np.max(tail) - np.min(tail) > 0
    assert f["strouhal"] == (np.max(tail) - np.min(tail)) * r.frequency / f["steady_speed"]
    # The tail is the end of the plate the outer water sees: r cos(theta), r the pivot's distance
    # to the bag's rest apex (98.98 mm), swinging about the centre line (x = 0).
    theta = s["fin.theta"][window]
    turned = np.abs(np.cos(theta)) > 0.02
    r = tail[turned] / np.cos(theta[turned])
    assert np.max(np.abs(r - 0.09898)) < 5e-6 and np.ptp(r) < 1e-15
    assert abs(np.max(tail) + np.min(tail)) < 0.05 * c["tail_excursion"][-1]


@pytest.fixture(scope="module")
def read_before_and_after(system):
    """The parameter set's robot from rest for 3 s, sampled before each step and after it."""
    return {read: swim.simulate(system, t_end=3.0, stop_when_steady=False, name=read, read=read)
            for read in ("before", "after")}


def test_the_power_comes_from_the_works_whenever_the_master_reads(read_before_and_after):
    """Read after the step (as fmpy.ssp does), a sample of an output with direct feedthrough
    mixes the state of t_k+1 with the inputs of t_k: the sample mean of P_actuator = tau ω moves
    by some 3 % (4.6 % for the drag-only fin). The works do not move: they are states, and
    P = ΔW / Δt."""
    before, after = read_before_and_after["before"], read_before_and_after["after"]
    s, h = before.series, 1e-3
    a, b = before.bounds[-2], before.bounds[-1]
    assert after.bounds == before.bounds and (a, b) == (2500, 3000)
    # The same run: the states agree at every sample (to rounding: the FMUs are not evaluated
    # at the same calls).
    for key in ("fin.theta", "fin.omega", "hull.swim_speed", "fin.W_actuator", "fin.W_thrust"):
        assert np.max(np.abs(after.series[key] - s[key])) < 1e-12 * np.max(np.abs(s[key])), key
    sample_means = {r: float(np.mean(run.series["fin.P_actuator"][a:b])) for r, run in read_before_and_after.items()}
    works = {r: run.figures["mean_power"] for r, run in read_before_and_after.items()}
    moved = (sample_means["after"] / sample_means["before"] - 1) * 100
    print(f"last cycle of 3 s: mean actuator power from the samples {sample_means['before'] * 1e3:.4f} mW (read before)"
          f", {sample_means['after'] * 1e3:.4f} mW (read after, {moved:+.2f} %);"
          f" from the works {works['before'] * 1e3:.4f} mW (before), {works['after'] * 1e3:.4f} mW (after)")
    assert sample_means["after"] > 1.02 * sample_means["before"]
    assert works["after"] == pytest.approx(works["before"], rel=1e-3)
    assert after.figures["efficiency"] == pytest.approx(before.figures["efficiency"], rel=1e-3)
    # The actuator's work: the applied torque, held over each step, times the angle it turned.
    theta, tau = s["fin.theta"], s["fin.tau_applied"]
    work = float(np.sum(tau[a:b] * np.diff(theta[a : b + 1])))
    assert works["before"] == pytest.approx(work / ((b - a) * h), rel=1e-6)
    print(f"the works' relative difference between the reads {abs(works['after'] / works['before'] - 1):.1e}; "
          f"sum of tau dtheta against the work {abs(work / ((b - a) * h) / works['before'] - 1):.1e}")
    # Read after the step, sample k + 1 holds the torque of step k.
    tau_after = after.series["fin.tau_applied"]
    assert works["after"] == pytest.approx(float(np.sum(tau_after[a + 1 : b + 1] * np.diff(theta[a : b + 1])))
                                           / ((b - a) * h), rel=1e-6)


def load_example():
    spec = importlib.util.spec_from_file_location("swim_example", ROOT / "examples" / "swim.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def assert_four_significant_figures(lines):
    """Every figure in the report's lines (or a title's) has 4 significant figures, trailing
    zeros included (2.100, 0.03394); the hull's mass, a parameter, is left out."""
    numbers = [n for line in lines for n in re.findall(r"\d+\.\d+", line.split(", M = ")[0])]
    assert numbers, lines
    for n in numbers:
        assert len(n.replace(".", "").lstrip("0")) == 4, (n, lines)


def test_the_example_reports_a_steady_run_to_four_figures_and_titles_the_film_and_fin(system, steady_run):
    example = load_example()
    lines = example.report(system, steady_run, {}).splitlines()
    assert lines[1].startswith("steady after ") and lines[2].startswith("steady swimming speed U ")
    assert_four_significant_figures(lines[2:])
    head, figures = example.title(system, steady_run, {}).split("\n")
    assert head == "swimming robot from rest, film EI 31.4 gf cm², fin 80 mm, k_A = 1"
    assert figures.startswith("steady: U = ") and ", St = " in figures
    assert lines[7].startswith("Strouhal number St ") and " A f / U, A = " in lines[7]
    assert_four_significant_figures([figures.split(": ", 1)[1]])
    short = swim.simulate(system, {"EI_gfcm2": 314.0, "fin_length": 0.09}, t_end=1.5)
    head, figures = example.title(system, short, {"EI_gfcm2": 314.0, "fin_length": 0.09}).split("\n")
    assert head == "swimming robot from rest, film EI 314 gf cm², fin 90 mm, k_A = 1"
    assert figures.startswith("not steady by 1.5 s, last cycle: U = ")
    assert_four_significant_figures([figures.split(": ", 1)[1]])


def test_a_short_run_is_not_steady_and_the_example_says_so(ssp_path, tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "swim.py"), "--ssp", str(ssp_path), "--t-end", "2",
                           "--set", "EI_gfcm2=3.14", "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    print(done.stdout)
    assert "film EI 3.14 gf cm2, fin 80 mm" in done.stdout
    assert "NOT steady by 2 s" in done.stdout
    lines = done.stdout.splitlines()
    assert lines[2].startswith("last-cycle mean speed U ") and "steady swimming" not in done.stdout
    assert_four_significant_figures(lines[2:9])
    assert (tmp_path / "swim.png").stat().st_size > 10_000
    rows = (tmp_path / "cycles.csv").read_text().splitlines()
    assert len(rows) == 1 + 4  # header and the four cycles of 2 s at 2 Hz
    assert rows[0].endswith(",efficiency [1],tail_excursion [m],strouhal [1]")
    t_end, u, *_, excursion, strouhal = map(float, rows[-1].split(","))
    assert strouhal == excursion * 2.0 / u and lines[7].split()[3] == load_example().sig(strouhal)
    bad = subprocess.run([sys.executable, str(ROOT / "examples" / "swim.py"), "--ssp", str(ssp_path), "--t-end", "2",
                          "--set", "C_hul=0.3", "--no-plot", "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and "unknown parameter C_hul" in bad.stderr


def test_names_resolve_to_the_components_parameters(system):
    resolved = swim.resolve({"EI_gfcm2": 3.14, "tau_max": 0.05, "rho_w": 1025.0, "hull.M": 0.5,
                             "amplitude_deg": 5.0}, system)
    assert resolved == {("fin", "EI"): pytest.approx(3.14 * cosim.GF_CM2), ("fin", "tau_max"): 0.05,
                        ("servo", "tau_max"): 0.05, ("hull", "rho_w"): 1025.0, ("fin", "water_density"): 1025.0,
                        ("hull", "M"): 0.5, ("servo", "amplitude"): pytest.approx(math.radians(5))}
    # k_A, a plain name, is the fin's alone: --set k_A=0 is the drag-only fin.
    assert swim.resolve({"k_A": 0.0}, system) == {("fin", "k_A"): 0.0}
    with pytest.raises(ValueError, match="EI_gfcm2 and fin.EI name the same parameter"):
        swim.resolve({"EI_gfcm2": 3.14, "fin.EI": 1e-6}, system)
    with pytest.raises(ValueError, match="unknown parameter hull.EI"):
        swim.resolve({"hull.EI": 1.0}, system)
    # The units of the sweep table's columns: an alias's own, else the FMU's (none for C_hull).
    units = {n: swim.unit(n, system) for n in ("EI_gfcm2", "amplitude_deg", "tau_max", "rho_w", "hull.M", "K_P",
                                               "fin.EI", "C_hull", "k_A")}
    assert units == {"EI_gfcm2": "gf.cm2", "amplitude_deg": "deg", "tau_max": "N.m", "rho_w": "kg/m3",
                     "hull.M": "kg", "K_P": "N.m/rad", "fin.EI": "N.m2", "C_hull": "1", "k_A": "1"}


def test_a_two_case_swim_sweep_runs_serially_and_on_dask(ssp_path, tmp_path, capsys):
    args = ["--swim", "--ssp", str(ssp_path), "--grid", "EI_gfcm2=3.14,314", "--t-end", "1.5", "--no-progress"]
    assert main([*args, "--serial", "--out", str(tmp_path / "serial")]) == 0
    printed = capsys.readouterr().out
    assert "2 case(s): 2 run, 0 already done, 0 failed" in printed
    lines = printed.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["EI_gfcm2", "status"])
    assert lines[start].split() == ["EI_gfcm2", "status", *swim.FIGURES]  # no case failed: no reason column
    assert lines[start + 1].split() == ["gf.cm2", "m/s", "N", "W", "1", "1", "1", "s"]  # steady, a flag, has none
    assert (tmp_path / "serial" / "figures_vs_EI_gfcm2.png").exists()
    assert (tmp_path / "serial" / "sweep.csv").read_text().splitlines()[0] == (
        "case,key,EI_gfcm2 [gf.cm2],status,steady_speed [m/s],mean_thrust [N],mean_power [W],efficiency [1],"
        "cost_of_transport [1],strouhal [1],t_steady [s],steady,message")
    sweep = Sweep(grid({"EI_gfcm2": [3.14, 314.0]}), t_end=1.5, step=1e-3)
    local = run(ssp_path, sweep, tmp_path / "dask", workers=2, progress=False, engine=swim)
    serial_table = (tmp_path / "serial" / "sweep.csv").read_bytes()
    assert local.table.read_bytes() == serial_table
    assert local.header[-len(swim.FIGURES) - 1:-1] == list(swim.FIGURES)
    for r in local.rows:
        assert r["status"] == "ok" and r["steady"] == 0.0 and math.isnan(r["t_steady"])  # 1.5 s: not steady
        assert r["steady_speed"] > 0 and r["mean_thrust"] > 0 and 0 < r["efficiency"] < 1
    again = run(ssp_path, sweep, tmp_path / "dask", serial=True, progress=False, engine=swim)
    assert (again.skipped, again.ran) == (2, 0)  # resumed: nothing to do


def test_a_swim_sweep_sweeps_k_A_and_the_reactive_fin_swims_several_times_faster(ssp_path, tmp_path, capsys):
    """--grid k_A=0,1 to steady swimming (the compiled master, about a second in all): the
    drag-only fin (k_A = 0, the chapter's model) and the outer water's reactive force at the
    theory's own added mass. The reactive robot swims several times faster and more efficiently,
    becomes steady sooner, and its Strouhal number is the lower; the table and the terminal give
    the Strouhal number beside the other figures. The example's --set k_A=0 is the drag-only run."""
    out = tmp_path / "sweep"
    assert main(["--swim", "--ssp", str(ssp_path), "--grid", "k_A=0,1", "--serial", "--no-progress", "--no-plots",
                 "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["k_A", "status"])
    assert lines[start].split() == ["k_A", "status", *swim.FIGURES] and "strouhal" in swim.FIGURES
    assert (out / "sweep.csv").read_text().splitlines()[0] == (
        "case,key,k_A [1],status,steady_speed [m/s],mean_thrust [N],mean_power [W],efficiency [1],"
        "cost_of_transport [1],strouhal [1],t_steady [s],steady,message")
    again = run(ssp_path, Sweep(grid({"k_A": [0.0, 1.0]}), t_end=60.0, step=1e-3), out, serial=True, progress=False,
                engine=swim)
    assert (again.ran, again.skipped) == (0, 2)  # the table, read back
    capsys.readouterr()
    drag, reactive = sorted(again.rows, key=lambda r: r["k_A"])
    for r in (drag, reactive):
        assert r["status"] == "ok" and r["steady"] == 1.0 and 0 < r["efficiency"] < 1 and r["strouhal"] > 0, r
    assert reactive["steady_speed"] > 3 * drag["steady_speed"]
    assert reactive["mean_thrust"] > 10 * drag["mean_thrust"] and reactive["efficiency"] > 10 * drag["efficiency"]
    assert reactive["t_steady"] < drag["t_steady"] and reactive["strouhal"] < 0.5 * drag["strouhal"]
    # The example's --set k_A=0 reaches fin.k_A: its report is the drag-only run's.
    example = load_example()
    assert example.main(["--ssp", str(ssp_path), "--set", "k_A=0", "--t-end", "2", "--no-plot", "--out",
                         str(tmp_path / "example")]) == 0
    report = capsys.readouterr().out.splitlines()
    assert report[0].startswith("film EI 31.4 gf cm2, fin 80 mm, k_A 0; hull M 0.4 kg")
    system = swim.load(FmuFile.read(ssp_path))
    short = swim.run(system, ssp_path, {"fin.k_A": 0.0}, 2.0, series=False).figures
    assert report[2].split()[4] == example.sig(short["steady_speed"] * 1e3)
    assert report[7].split()[3] == example.sig(short["strouhal"])
    print("\n".join(lines + report))


def test_a_refused_case_is_a_failed_row_with_the_fmu_message(ssp_path, tmp_path):
    sweep = Sweep(grid({"EI_gfcm2": [-3.14]}), t_end=1.0, step=1e-3)
    (row,) = run(ssp_path, sweep, tmp_path, serial=True, progress=False, engine=swim).rows
    assert row["status"] == "failed" and "EI: must be positive" in row["message"]
    assert all(math.isnan(row[k]) for k in swim.FIGURES)
    with pytest.raises(ValueError, match="unknown parameter"):
        run(ssp_path, Sweep(grid({"C_hul": [0.3]}), t_end=1.0), tmp_path / "x", serial=True, engine=swim)


def test_a_swim_sweep_sweeps_the_gaits_shape(ssp_path, tmp_path):
    """Servo.fmu's squareness is a sweep name like any (a plain name, or servo.squareness): a
    squarer stroke of the same amplitude and frequency asks more of the motor and pushes harder."""
    sweep = Sweep(grid({"squareness": [0.0, 4.0]}), t_end=2.0, step=1e-3)
    rows = run(ssp_path, sweep, tmp_path, serial=True, progress=False, engine=swim).rows
    sine, square = sorted(rows, key=lambda r: r["squareness"])
    assert sine["status"] == square["status"] == "ok", (sine["message"], square["message"])
    assert square["mean_power"] > 1.05 * sine["mean_power"], (sine["mean_power"], square["mean_power"])
    assert square["mean_thrust"] > sine["mean_thrust"], (sine["mean_thrust"], square["mean_thrust"])
    # The sine is the parameter set's run (squareness 0 is the chapter's reference, to the bit).
    system = swim.load(FmuFile.read(ssp_path))
    assert sine["mean_power"] == swim.run(system, ssp_path, {}, 2.0, series=False).figures["mean_power"]


def test_swim_plots_label_every_figure_and_leave_a_figure_no_case_has_blank(tmp_path):
    """A 2 x 2 --swim grid whose cases did not become steady: t_steady is NaN in every case, and
    its heat map stays blank instead of failing."""
    from lamfin_sweep import plots

    rows = [{"case": i, "status": "ok", "EI_gfcm2": ei, "fin_length": fl, "steady_speed": 0.05 + fl - 0.07,
             "mean_thrust": 0.002 * ei ** 0.1, "mean_power": 0.006, "efficiency": 0.1 + 0.01 * i,
             "cost_of_transport": 0.3, "t_steady": math.nan, "steady": 0.0}
            for i, (ei, fl) in enumerate([(3.14, 0.07), (3.14, 0.09), (314.0, 0.07), (314.0, 0.09)])]
    paths = plots.plot_sweep(rows, ["EI_gfcm2", "fin_length"], True, tmp_path, swim.TITLE.format(t_end=2),
                             swim.PLOTTED)
    assert [p.name for p in paths] == ["figures_vs_EI_gfcm2.png", "figures_vs_fin_length.png", "heatmaps.png"]
    fig = plots.heatmaps_figure(rows, "EI_gfcm2", "fin_length", "t", swim.PLOTTED)
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles == [plots.label(f) for f in swim.PLOTTED]
    assert "[mm/s]" in titles[0] and "[%]" in titles[3] and "not steady" in titles[5]


def test_a_swim_sweep_through_a_scheduler_equals_the_serial_run(ssp_path, tmp_path):
    """--swim --scheduler: a scheduler and two workers as processes, without this package on
    their path (it is shipped); the table is the serial run's, byte for byte."""
    from distributed import Client

    from conftest import PYTHON_DIR
    from test_cluster import START_TIMEOUT, Cluster

    sweep = Sweep(grid({"EI_gfcm2": [3.14, 314.0]}), t_end=1.5, step=1e-3)
    serial = run(ssp_path, sweep, tmp_path / "serial", serial=True, progress=False, engine=swim)
    cluster = Cluster(tmp_path)
    try:
        cluster.start_scheduler()
        for name in ("worker0", "worker1"):
            cluster.start_worker(name)
        with Client(cluster.address, timeout=START_TIMEOUT) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT)
        cli = subprocess.run([sys.executable, "-m", "lamfin_sweep", "--swim", "--ssp", str(ssp_path), "--scheduler",
                              cluster.address, "--grid", "EI_gfcm2=3.14,314", "--t-end", "1.5", "--no-plots",
                              "--no-progress", "--out", str(tmp_path / "cluster")],
                             cwd=PYTHON_DIR, capture_output=True, text=True, timeout=300)
        assert cli.returncode == 0, cli.stderr
        with Client(cluster.address) as client:
            ran = client.run(lambda: sorted(m for m in sys.modules if m.startswith("lamfin_sweep")))
    finally:
        cluster.stop()
    assert "2 case(s): 2 run, 0 already done, 0 failed" in cli.stdout
    assert (tmp_path / "cluster" / "sweep.csv").read_bytes() == serial.table.read_bytes()
    assert any("lamfin_sweep.swim" in modules for modules in ran.values())


# A designer's hull (--hull): a third-party FMU built here with pythonfmu, named unlike ours.
SURGE = dict(hull_pythonfmu.DEFAULTS)  # m 0.09 kg + m_added 0.01 kg, c_lin 0.02 N s/m, c_quad 0.6 N s2/m2
SURGE_NAMES = ["--hull-thrust", "F_prop", "--hull-speed", "u", "--hull-mass", "m"]


@pytest.fixture(scope="module")
def surge_fmu(tmp_path_factory):
    return hull_pythonfmu.build(tmp_path_factory.mktemp("surge"))


@pytest.fixture
def packed_here(fmu_dir, tmp_path, monkeypatch):
    """The .ssp that --hull packs goes to tmp_path (swim-<hull>.ssp), with the FMUs of fmu_dir."""
    monkeypatch.setattr(swim, "SSP_PATH", tmp_path / "swim.ssp")
    monkeypatch.setattr(swim, "FMU_DIR", fmu_dir)
    return tmp_path


def balance_speed(thrust, c_lin, c_quad):
    """The U of c_lin U + c_quad U^2 = thrust."""
    return (-c_lin + math.sqrt(c_lin ** 2 + 4 * c_quad * thrust)) / (2 * c_quad)


def test_a_designers_hull_swims_in_the_swim_script_to_its_thrust_drag_balance(surge_fmu, packed_here, capsys):
    example = load_example()
    out = packed_here / "out"
    assert example.main(["--hull", str(surge_fmu), *SURGE_NAMES, "--t-end", "15", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    print(printed)
    # The packed .ssd: the designer's FMU as the hull, its connectors, the two connections by its
    # names, none of our hull's parameters, and the mass named in the master annotation.
    ssp = packed_here / "swim-SurgeBody.ssp"
    structure = swim.read_structure(ssp)
    assert structure.components["hull"] == "resources/SurgeBody.fmu"
    assert not any(c == "hull" for c, _ in structure.parameters) and ("fin", "EI") in structure.parameters
    assert structure.hull_mass == "m"
    root = ET.fromstring(__import__("zipfile").ZipFile(ssp).read("SystemStructure.ssd"))
    ns = {"ssd": swim.NS["ssd"], "ssc": swim.NS["ssc"]}
    hull = root.find("ssd:System/ssd:Elements/ssd:Component[@name='hull']", ns)
    connectors = [(c.get("name"), c.get("kind"), c.find("ssc:Real", ns).get("unit"))
                  for c in hull.find("ssd:Connectors", ns)]
    assert connectors == [("F_prop", "input", "N"), ("u", "output", "m/s"), ("x", "output", "m"),
                          ("m", "parameter", "kg"), ("m_added", "parameter", "kg"), ("c_lin", "parameter", "N.s/m"),
                          ("c_quad", "parameter", "N.s2/m2")]
    system = swim.load(FmuFile.read(ssp))
    assert [str(c) for c in system.plan] == [*EXPECTED_PLAN[:3], "hull.u -> fin.swim_speed",
                                             "fin.thrust -> hull.F_prop"]
    assert system.speed == "hull.u" and system.record["hull"] == ("u",) and system.read_back["hull"] == ("m",)
    # rho_w, one water for our hull and the fin, sets the fin's alone here (this hull has no rho_w).
    assert swim.resolve({"rho_w": 1025.0}, system) == {("fin", "water_density"): 1025.0}
    from lxml import etree
    from fmpy.ssp.ssd import read_ssd

    with __import__("zipfile").ZipFile(ssp) as z:
        for entry, xsd in (("SystemStructure.ssd", "SystemStructureDescription.xsd"),
                           ("resources/swim.ssv", "SystemStructureParameterValues.xsd")):
            schema = etree.XMLSchema(file=str(SCHEMA / xsd))
            assert schema.validate(etree.fromstring(z.read(entry))), f"{entry}: {schema.error_log}"
    assert len(read_ssd(str(ssp)).system.connections) == 5
    # The report: the designer's hull by model and mass, no drag or distance it does not have.
    lines = printed.splitlines()
    assert lines[0] == "film EI 31.4 gf cm2, fin 80 mm, k_A 1; hull SurgeBody, m 0.09 kg"
    assert lines[1].startswith("steady after ") and lines[2].startswith("steady swimming speed U ")
    assert "(hull drag: n/a, the hull has no output hull_drag)" in lines[3]
    assert not any("distance" in line for line in lines)
    rows = (out / "cycles.csv").read_text().splitlines()
    assert rows[0] == ("t_end [s],U [m/s],thrust [N],P_actuator [W],U_thrust [W],efficiency [1],tail_excursion [m],"
                       "strouhal [1]")
    t_end, u, thrust, power, *_ = map(float, rows[-1].split(","))
    assert lines[6].split()[3] == example.sig(power / (SURGE["m"] * swim.G * u))  # the dry mass m, as mapped
    # Steady: the mean thrust balances c_lin U + c_quad U^2 at the steady speed, to 1 %.
    expected = balance_speed(thrust, SURGE["c_lin"], SURGE["c_quad"])
    print(f"SurgeBody: steady after {t_end:g} s at U = {u * 1e3:.4f} mm/s, mean thrust {thrust * 1e3:.4f} mN, "
          f"balance speed {expected * 1e3:.4f} mm/s ({(u / expected - 1) * 100:+.3f} %)")
    assert t_end < 15 and abs(u - expected) < 0.01 * expected
    assert (out / "swim.png").stat().st_size > 10_000


def test_a_swim_sweep_runs_a_designers_hull_on_dask(surge_fmu, packed_here, capsys):
    """--swim --hull on a LocalCluster: the workers, fresh processes, load the pythonfmu hull too."""
    out = packed_here / "sweep"
    assert main(["--swim", "--hull", str(surge_fmu), *SURGE_NAMES, "--grid", "hull.c_quad=0.6,1.2", "--t-end", "15",
                 "--workers", "2", "--no-plots", "--no-progress", "--out", str(out)]) == 0
    print(capsys.readouterr().out)
    header = (out / "sweep.csv").read_text().splitlines()[0]
    assert header.startswith("case,key,hull.c_quad [N.s2/m2],status,steady_speed [m/s]")
    again = run(packed_here / "swim-SurgeBody.ssp", Sweep(grid({"hull.c_quad": [0.6, 1.2]}), t_end=15.0), out,
                serial=True, progress=False, engine=swim)
    assert (again.ran, again.skipped) == (0, 2)  # the table, read back: resumed, nothing to run
    rows = again.rows
    for r in rows:
        assert r["status"] == "ok" and r["steady"] == 1.0, r
        expected = balance_speed(r["mean_thrust"], SURGE["c_lin"], r["hull.c_quad"])
        print(f"c_quad {r['hull.c_quad']:g}: U = {r['steady_speed'] * 1e3:.4f} mm/s, balance {expected * 1e3:.4f} mm/s")
        assert abs(r["steady_speed"] - expected) < 0.01 * expected
        assert r["cost_of_transport"] == pytest.approx(r["mean_power"] / (SURGE["m"] * swim.G * r["steady_speed"]),
                                                       rel=1e-12)
    assert rows[1]["steady_speed"] < 0.9 * rows[0]["steady_speed"]  # twice the quadratic drag: slower


def test_a_hull_without_the_thrust_input_or_the_speed_output_is_refused_by_name(surge_fmu, packed_here, capsys):
    # Our names by default: this hull has neither, and the refusal lists its own and the options.
    with pytest.raises(FmuError) as refused:
        swim.build_ssp(hull=surge_fmu)
    message = str(refused.value)
    assert "(SurgeBody): it has no Real input 'thrust'" in message and "its Real inputs: F_prop" in message
    assert "--hull-thrust NAME" in message
    assert "no Real output 'swim_speed'" in message and "its Real outputs: u, x" in message
    assert "--hull-speed NAME" in message
    # Refused before any run: the script writes nothing, and the sweep runs no case.
    example = load_example()
    assert example.main(["--hull", str(surge_fmu), "--hull-speed", "u", "--out", str(packed_here / "out")]) == 2
    err = capsys.readouterr().err
    assert "no Real input 'thrust'" in err and "F_prop" in err and "swim_speed" not in err
    assert not (packed_here / "out").exists() and not (packed_here / "swim-SurgeBody.ssp").exists()
    assert main(["--swim", "--hull", str(surge_fmu), "--hull-thrust", "F_prop", "--out", str(packed_here / "s"),
                 "--serial"]) == 2
    assert "no Real output 'swim_speed'" in capsys.readouterr().err and not (packed_here / "s").exists()
    with pytest.raises(ValueError, match="--hull-thrust maps the names of a --hull FMU"):
        swim.pack(thrust="F_prop")
    # A hull with no input at all.
    deaf = hull_pythonfmu.build(packed_here / "deaf", "surge_body_without_input", with_input=False)
    with pytest.raises(FmuError, match="it has no Real input 'F_prop' .*; its Real inputs: none; name the right one "
                                       "with --hull-thrust NAME$"):
        swim.build_ssp(hull=deaf, hull_thrust="F_prop", hull_speed="u")
    # A hull that does not declare its outputs' dependencies seems to feed its thrust straight
    # through to its speed: refused as an algebraic loop, saying why.
    silent = hull_pythonfmu.build(packed_here / "silent", "surge_body_undeclared", declare_dependencies=False)
    ssp = swim.build_ssp(hull=silent, hull_thrust="F_prop", hull_speed="u")
    with pytest.raises(FmuError, match=r"algebraic loop: .*hull\.u -> fin\.swim_speed.*\(hull\.u: its FMU's "
                                       "ModelStructure declares no dependencies"):
        swim.load(FmuFile.read(ssp))


def test_a_hull_that_names_no_mass_has_no_cost_of_transport(surge_fmu, packed_here):
    """Without --hull-mass, this hull has no M: the .ssd names no hullMass, and the cost of
    transport is NaN, which the report says."""
    ssp = swim.build_ssp(hull=surge_fmu, hull_thrust="F_prop", hull_speed="u")
    system = swim.load(FmuFile.read(ssp))
    assert system.structure.hull_mass is None and system.read_back["hull"] == ()
    r = swim.simulate(system, t_end=1.0)
    assert math.isnan(r.mass) and math.isnan(r.figures["cost_of_transport"]) and r.hull == {}
    assert r.figures["mean_power"] > 0 and r.figures["steady_speed"] > 0
    lines = load_example().report(system, r, {}).splitlines()
    assert lines[0].endswith("; hull SurgeBody, no mass parameter")
    assert lines[6].split() == ["cost", "of", "transport", "n/a", "the", "hull", "names", "no", "mass", "parameter",
                                "(--hull-mass", "NAME)"]
