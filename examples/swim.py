#!/usr/bin/env python3
"""The swimming robot: the chapter's PD servo drives the laminated fin, the fin's thrust pushes
a rigid hull, and the hull's speed is the flow the fin swims in. Three FMUs (Servo, LaminatedFin,
Hull) wired by examples/swim/SystemStructure.ssd with its parameter set resources/swim.ssv,
packed with the FMUs of target/fmu into target/ssp/swim.ssp (the fin with the outer water's
reactive force, k_A = 1; --set k_A=0 is the drag-only fin), and run from rest until the
swimming is steady (the cycle-mean speed changes by less than 0.1 % from one stroke cycle to the
next) by the compiled master target/release/lamfin-swim, which the sweep's --swim mode uses too
(--master python runs lamfin_sweep.swim's Python master instead, its cross-check; docs/swim.md
says why neither is fmpy.ssp's). --fmi 3 packs the FMI 3.0 FMUs of target/fmu/fmi3 instead, into
target/ssp-fmi3/swim.ssp: the same models and shared library, which swim to the same bits (both
masters run either version, as each FMU's modelDescription says). --hull FILE.fmu swims your own
hull instead of Hull.fmu (any FMI 2.0 Co-Simulation FMU with a thrust input and a speed output;
--hull-thrust, --hull-speed and --hull-mass map its names, --set hull.NAME=VALUE sets its
parameters).

Prints the steady speed, mean thrust, mean actuator power, propulsive efficiency, cost of
transport and Strouhal number (the last stroke cycle's, to 4 significant figures; a run not
steady by --t-end calls its speed the last-cycle mean speed), and writes into --out (out/swim):

  swim.png     swimming speed, thrust (with the hull's drag) and efficiency against time
  cycles.csv   the means of every stroke cycle: end time, U, thrust, hull drag (if the hull
               has an output hull_drag), P_actuator, U*thrust, efficiency, the tail's
               excursion peak to peak and the Strouhal number
"""

import argparse
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from lamfin_sweep import swim  # noqa: E402
from lamfin_sweep.fmu import FmuError, FmuFile  # noqa: E402
from lamfin_sweep.cosim import CaseError, GF_CM2  # noqa: E402


def setting(text):
    name, sep, value = text.partition("=")
    try:
        if not (sep and name):
            raise ValueError
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--set wants NAME=NUMBER, got {text!r}") from None


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ssp", help="the system (default: target/ssp/swim.ssp, packed afresh from examples/swim "
                                 "and target/fmu)")
    p.add_argument("--fmi", type=int, choices=swim.FMI_VERSIONS,
                   help="the FMI version of the FMUs packed: 2 (target/fmu into target/ssp/swim.ssp, the default) "
                        "or 3 (the FMI 3.0 FMUs of target/fmu/fmi3 into target/ssp-fmi3/swim.ssp; the same models, "
                        "the same figures to the bit)")
    swim.add_hull_options(p, "--set hull.NAME=VALUE")
    p.add_argument("--t-end", type=float, help="longest run [s] (default: the .ssd's stopTime)")
    p.add_argument("--set", type=setting, action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter over the parameter set's: EI_gfcm2, fin_length, k_A (0: drag only), M, C_hull, "
                        "A_hull, rho_w, U_start, amplitude_deg, K_P, ..., or component.parameter (repeat for more)")
    p.add_argument("--master", choices=("compiled", "python"), default="compiled",
                   help="who steps the FMUs: the compiled master (target/release/lamfin-swim) or the Python one over "
                        "fmpy, its cross-check (default: %(default)s)")
    p.add_argument("--out", default="out/swim", help="output folder (default: %(default)s)")
    p.add_argument("--no-plot", action="store_true", help="print the figures only")
    return p


def sig(x):
    """A figure to 4 significant figures, trailing zeros kept: 2.100, 12.89, 0.03300."""
    return f"{x:#.4g}"


def film_and_fin(system, params):
    """(EI [gf cm2], fin length [mm], k_A) of the run: the case's values over the parameter set's
    (k_A: the fin FMU's start value if neither sets it)."""
    values = {**system.structure.parameters, **swim.resolve(params, system)}
    k_a = values.get(("fin", "k_A"), system.members["fin"].unpacked.variables.start("k_A"))
    return values[("fin", "EI")] / GF_CM2, values[("fin", "fin_length")] * 1e3, k_a


def hull_line(system, run):
    """What the hull is: ours with its parameters, or a designer's by model and mass."""
    h, model = run.hull, system.members["hull"].model_identifier
    if model == "Hull":
        return (f"hull M {h['M']:g} kg, C_hull {h['C_hull']:g}, A_hull {h['A_hull'] * 1e4:g} cm2, "
                f"rho_w {h['rho_w']:g} kg/m3, U_start {h['U_start']:g} m/s")
    mass = system.structure.hull_mass
    return f"hull {model}" + (f", {mass} {run.mass:g} kg" if mass else ", no mass parameter")


def report(system, run, params):
    ei, fin_mm, k_a = film_and_fin(system, params)
    f = run.figures
    last = {k: v[-1] for k, v in run.cycles.items()}
    state = (f"steady after {run.t_steady:g} s ({len(run.cycles['U'])} cycles)" if run.steady
             else f"NOT steady by {run.t_steady:g} s: the figures are those of the last cycle")
    speed = "steady swimming speed U" if run.steady else "last-cycle mean speed U"
    mass = system.structure.hull_mass
    drag = (f"(hull drag 1/2 rho C A U|U|: {sig(last['drag'] * 1e3)} mN)" if "hull.hull_drag" in run.series
            else "(hull drag: n/a, the hull has no output hull_drag)")
    cost = (f"{sig(f['cost_of_transport']):>10}        mean(P) / (M g U), M = {run.mass:g} kg" if mass
            else f"{'n/a':>10}        the hull names no mass parameter (--hull-mass NAME)")
    excursion = f"A = {sig(last['tail_excursion'] * 1e3)} mm, the tail's excursion peak to peak"
    strouhal = (f"{sig(f['strouhal']):>10}        A f / U, {excursion}" if not math.isnan(f["strouhal"])
                else f"{'n/a':>10}        U is not positive ({excursion})")
    lines = [
        f"film EI {ei:g} gf cm2, fin {fin_mm:g} mm, k_A {k_a:g}; {hull_line(system, run)}",
        state,
        f"{speed:<27}{sig(f['steady_speed'] * 1e3):>10} mm/s   ({sig(f['steady_speed'] * 1e3 / fin_mm)} fin lengths/s)",
        f"mean thrust T              {sig(f['mean_thrust'] * 1e3):>10} mN     {drag}",
        f"mean actuator power P      {sig(f['mean_power'] * 1e3):>10} mW",
        f"propulsive efficiency      {sig(f['efficiency'] * 100):>10} %      mean(U T) / mean(P) = "
        f"{sig(last['P_thrust'] * 1e3)} mW / {sig(last['P_actuator'] * 1e3)} mW",
        f"cost of transport          {cost}",
        f"Strouhal number St         {strouhal}",
    ]
    if "hull.distance" in run.series:
        lines.append(f"distance swum              {sig(run.series['hull.distance'][-1]):>10} m")
    return "\n".join(lines)


def title(system, run, params):
    """The plot's title: the film and the fin, then the figures (the last cycle's means)."""
    ei, fin_mm, k_a = film_and_fin(system, params)
    f = run.figures
    state = "steady" if run.steady else f"not steady by {run.t_steady:g} s, last cycle"
    return (f"swimming robot from rest, film EI {ei:g} gf cm², fin {fin_mm:g} mm, k_A = {k_a:g}\n"
            f"{state}: U = {sig(f['steady_speed'] * 1e3)} mm/s, T = {sig(f['mean_thrust'] * 1e3)} mN, "
            f"P = {sig(f['mean_power'] * 1e3)} mW, efficiency {sig(f['efficiency'] * 100)} %, "
            f"St = {sig(f['strouhal'])}")


def write_cycles(run, path):
    """The cycle means, one row a cycle (no hull_drag column for a hull without that output)."""
    c = run.cycles
    drag = "hull.hull_drag" in run.series
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t_end [s]", "U [m/s]", "thrust [N]", *(["hull_drag [N]"] if drag else []), "P_actuator [W]",
                    "U_thrust [W]", "efficiency [1]", "tail_excursion [m]", "strouhal [1]"])
        for i in range(len(c["U"])):
            eta = c["P_thrust"][i] / c["P_actuator"][i] if c["P_actuator"][i] > 0 else math.nan
            st = c["tail_excursion"][i] * run.frequency / c["U"][i] if c["U"][i] > 0 else math.nan
            w.writerow([repr(float(x)) for x in (c["t_end"][i], c["U"][i], c["thrust"][i],
                                                 *([c["drag"][i]] if drag else []), c["P_actuator"][i],
                                                 c["P_thrust"][i], eta, c["tail_excursion"][i], st)])


def plot(run, title, path):
    s, c = run.series, run.cycles
    t_mid = c["t_end"] - 0.5 / run.frequency
    fig, (ax_u, ax_t, ax_e) = plt.subplots(3, 1, figsize=(9, 9), sharex=True, layout="constrained")
    fig.suptitle(title, fontsize=10)
    ax_u.plot(s["t"], s[run.speed] * 1e3, lw=0.8, label="U(t)")
    ax_u.plot(t_mid, c["U"] * 1e3, "o", ms=3, label="mean of each stroke cycle")
    ax_u.set_ylabel("swimming speed U [mm/s]")
    ax_t.plot(s["t"], s["fin.thrust"] * 1e3, lw=0.4, color="0.6", label="thrust T(t)")
    ax_t.plot(t_mid, c["thrust"] * 1e3, "o", ms=3, color="C0", label="mean thrust of each cycle")
    if "hull.hull_drag" in s:  # a designer's hull may not say its drag
        ax_t.plot(s["t"], s["hull.hull_drag"] * 1e3, color="C3", lw=1.2, label="hull drag ½ ρ C A U|U|")
    ax_t.set_ylabel("force [mN]")
    eta = np.where(c["P_actuator"] > 0, c["P_thrust"] / np.where(c["P_actuator"] > 0, c["P_actuator"], 1), np.nan)
    ax_e.plot(t_mid, eta * 100, "o-", ms=3, label="mean(U T) / mean(P_actuator), per cycle")
    ax_e.set_ylabel("propulsive efficiency [%]")
    ax_e.set_xlabel("time t [s]")
    for ax in (ax_u, ax_t, ax_e):
        if run.steady:
            ax.axvline(run.t_steady, color="k", ls=":", lw=0.8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="best")
        ax.ticklabel_format(style="plain", useOffset=False)  # no offsets, no 1e-3 factors
    if run.steady:
        ax_u.text(run.t_steady, 0, " steady ", ha="right", va="bottom", fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    args = parser().parse_args(argv)
    params = dict(args.set)
    try:
        path = swim.pack(args.ssp, args.hull, args.hull_thrust, args.hull_speed, args.hull_mass, args.fmi)
        system = swim.load(FmuFile.read(path))
        if args.master == "compiled":
            run = swim.run(system, path, params, args.t_end)
        else:
            run = swim.simulate(system, params, args.t_end, name="swim")
    except (FmuError, ValueError, FileNotFoundError, CaseError) as e:
        print(f"swim.py: error: {e}", file=sys.stderr)
        return 2
    print(report(system, run, params))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_cycles(run, out / "cycles.csv")
    print(f"table: {out / 'cycles.csv'}")
    if not args.no_plot:
        plot(run, title(system, run, params), out / "swim.png")
        print(f"plot: {out / 'swim.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
