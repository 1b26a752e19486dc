"""python -m lamfin_sweep: run a sweep of the laminated fin FMU under the chapter's servo."""

import argparse
import importlib.util
import re
import sys
import time

from . import cosim, plots, swim
from .cosim import FIGURES
from .design import Range, grid, latin_hypercube
from .fmu import FmuError
from .runner import Sweep, run, write_parquet_table

# The default sweep: film stiffness from the chapter's softest to its stiffest film, four
# steps a decade (the three films 3.14, 31.4, 314 gf cm^2 among them), at three fin lengths
# about the chapter's 80 mm (the film's shape, with its apex at 99 mm, stays the chapter's).
DEFAULT_AXES = {
    "EI_gfcm2": [3.14, 5.58, 9.93, 17.7, 31.4, 55.8, 99.3, 177.0, 314.0],
    "fin_length": [0.07, 0.08, 0.09],
}

SUMMARY_ROWS = 60  # a sweep of more cases has no table in the terminal, only its failures
REASON_WIDTH = 150  # characters of a failed case's message in the terminal (one FMU message fits)
# fmpy's words on a refused call, redundant when the FMU's message (which names the call) follows.
FMPY_PREFIX = re.compile(r"^(fmi2\w+) failed with status \d+ \(\w+\)\. (?=\1: )")

EPILOG = """\
names: the FMU's parameters (EI [N m2], fin_length [m], drag_coefficient, tau_max, ...),
EI_gfcm2 (EI in gf cm2), and the servo's K_P, K_D, amplitude_deg, frequency [Hz].
Without --grid or --lhs: the default sweep (EI_gfcm2 3.14..314 in 9 steps x fin_length 0.07,
0.08, 0.09). A table that already holds some of the cases is resumed: its cases are not run
again, the failed ones included (see --retry-failed and --fresh).
--swim: each case is the swimming robot of examples/swim (servo, fin and hull FMUs, coupled
through the swimming speed) run until it swims steadily; names also take the fin's k_A (the
outer water's added-mass factor: 1 in the parameter set, 0 for the drag-only fin), the hull's
M, C_hull, A_hull, rho_w (the water, also the fin's), U_start, any component.parameter, and
amplitude_deg; the default is EI_gfcm2 3.14, 31.4, 314 x fin_length 0.07, 0.08, 0.09; the
figures include the Strouhal number, the tail's excursion times the frequency over U
(docs/swim.md).
--swim --hull FILE.fmu: your own hull FMU in place of Hull.fmu; --hull-thrust, --hull-speed and
--hull-mass map its names, hull.NAME its parameters (rho_w then sets the fin's water only,
unless the hull has a parameter rho_w).
sweep.csv: a row per case; a column with a unit has it in its heading (fin_length [m],
mean_thrust [N], efficiency [1]: a fraction); the printed table gives its units under its names.
"""


def _pair(text, what):
    name, sep, value = text.partition("=")
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"{what} wants NAME=..., got {text!r}")
    return name, value


def _grid_axis(text):
    name, values = _pair(text, "--grid")
    try:
        return name, [float(v) for v in values.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--grid {name}: values must be numbers, got {values!r}") from None


def _range(text):
    name, spec = _pair(text, "--range")
    parts = spec.split(":")
    try:
        if len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] != "log"):
            raise ValueError
        r = Range(float(parts[0]), float(parts[1]), len(parts) == 3)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--range wants NAME=LOW:HIGH or NAME=LOW:HIGH:log, got {text!r}") from None
    if r.log and r.low <= 0:
        raise argparse.ArgumentTypeError(f"--range {name}: a log range must be positive")
    return name, r


def _setting(text):
    name, value = _pair(text, "--set")
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--set {name}: value must be a number, got {value!r}") from None


def parser():
    p = argparse.ArgumentParser(prog="python -m lamfin_sweep", description=__doc__, epilog=EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default="target/fmu/LaminatedFin.fmu", help="the FMU (default: %(default)s)")
    p.add_argument("--out", default="out/sweep", help="output folder: sweep.csv and the PNGs (default: %(default)s)")
    design = p.add_argument_group("the cases")
    design.add_argument("--grid", type=_grid_axis, action="append", default=[], metavar="NAME=V1,V2,...",
                        help="a grid axis (repeat for more; the first varies slowest)")
    design.add_argument("--lhs", type=int, metavar="N", help="a Latin hypercube of N cases over the --range's")
    design.add_argument("--range", type=_range, action="append", default=[], metavar="NAME=LOW:HIGH[:log]",
                        help="a Latin-hypercube range")
    design.add_argument("--seed", type=int, default=0, help="the Latin hypercube's seed (default: %(default)s)")
    design.add_argument("--set", type=_setting, action="append", default=[], metavar="NAME=VALUE",
                        help="a setting for every case")
    design.add_argument("--t-end", type=float,
                        help="horizon of each case [s] (default: 3; --swim: the .ssd's stopTime, at most)")
    design.add_argument("--step", type=float,
                        help="servo sample and communication step [s] (default: 0.001; --swim: the .ssd's)")
    swimming = p.add_argument_group("the swimming robot (docs/swim.md)")
    swimming.add_argument("--swim", action="store_true",
                          help="run the coupled servo + fin + hull system per case, to steady swimming")
    swimming.add_argument("--ssp", metavar="FILE",
                          help="the system (default: target/ssp/swim.ssp, packed from examples/swim and target/fmu)")
    swim.add_hull_options(swimming, "hull.NAME")
    where = p.add_argument_group("where the cases run (default: a local Dask cluster, one worker per core)")
    where.add_argument("--workers", type=int, help="local workers (default: the number of cores)")
    where.add_argument("--serial", action="store_true", help="run in this process, one case after another")
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    where.add_argument("--scheduler-file", metavar="FILE", help="an existing Dask scheduler, by its scheduler file")
    out = p.add_argument_group("output")
    out.add_argument("--fresh", action="store_true", help="ignore the rows an earlier run left in the table")
    out.add_argument("--retry-failed", action="store_true",
                     help="run again the cases the table holds as failed; its other rows stay")
    out.add_argument("--parquet", action="store_true", help="also write sweep.parquet (needs pyarrow)")
    out.add_argument("--no-plots", action="store_true", help="write the table only")
    out.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def build_sweep(args, default_axes=DEFAULT_AXES):
    if args.lhs is not None and args.grid:
        raise ValueError("choose --grid or --lhs, not both")
    fixed = dict(args.set)
    if args.lhs is not None:
        if args.lhs < 1 or not args.range:
            raise ValueError("--lhs N needs N >= 1 and at least one --range")
        points = latin_hypercube(dict(args.range), args.lhs, args.seed)
        return Sweep(points, fixed, args.t_end, args.step)
    if args.range:
        raise ValueError("--range belongs to --lhs")
    axes = dict(args.grid) if args.grid else default_axes
    return Sweep(grid(axes), fixed, args.t_end, args.step, axes)


def reason(message, width=REASON_WIDTH):
    """A failed case's message for the terminal, on `width` characters at most: fmpy's words on
    the refused call ("fmi2DoStep failed with status 3 (error). ") dropped when the FMU's own,
    which name the call, follow; the rest cut with an ellipsis. The table keeps it whole."""
    text = FMPY_PREFIX.sub("", message)
    return text if len(text) <= width else text[: width - 1] + "…"


def summary(outcome, names, figures=FIGURES):
    """The table in short, for the terminal: a line of column names, a line of their units (the
    table's), then a line per case. When some case failed, a column of reasons ends the table."""
    head = [*names, "status", *figures]
    widths = [max(14, len(h)) for h in head]
    lines = ["  ".join(f"{h:>{w}}" for h, w in zip(head, widths)) + ("  reason" if outcome.failed else ""),
             "  ".join(f"{outcome.units.get(h, ''):>{w}}" for h, w in zip(head, widths)).rstrip()]
    for r in outcome.rows:
        cells = [f"{r[h]:>{w}}" if h == "status" else f"{r[h]:{w}.6g}" for h, w in zip(head, widths)]
        if r["status"] != "ok":
            cells.append(reason(r["message"]))
        lines.append("  ".join(cells))
    return "\n".join(lines)


def failures(outcome, names, limit=10):
    """The failed cases and their reasons (the first `limit`), for a table too long to print."""
    failed = [r for r in outcome.rows if r["status"] != "ok"]
    lines = []
    for r in failed[:limit]:
        params = ", ".join(f"{n}={r[n]:g}" for n in names)
        lines.append(f"failed: case {r['case']} ({params}): {reason(r['message'])}")
    if len(failed) > limit:
        lines.append(f"failed: {len(failed) - limit} more case(s), see the table's message column")
    return "\n".join(lines)


def main(argv=None):
    args = parser().parse_args(argv)
    if sum(map(bool, (args.serial, args.scheduler, args.scheduler_file))) > 1:
        parser().error("choose one of --serial, --scheduler, --scheduler-file")
    if args.fresh and args.retry_failed:
        parser().error("choose --fresh (every case again) or --retry-failed (the failed ones again)")
    hull_options = [o for o in ("hull", "hull_thrust", "hull_speed", "hull_mass") if getattr(args, o) is not None]
    if hull_options and not args.swim:
        parser().error(f"--{hull_options[0].replace('_', '-')} belongs to --swim")
    if args.parquet and importlib.util.find_spec("pyarrow") is None:
        parser().error("--parquet needs pyarrow (pip install pyarrow)")
    start = time.perf_counter()
    engine, path, default_axes = cosim, args.fmu, DEFAULT_AXES
    try:
        if args.swim:
            engine = swim.Engine(str(swim.master_path()))
            path, default_axes = swim.prepare(args), swim.DEFAULT_AXES
        args.t_end = 3.0 if args.t_end is None else args.t_end
        args.step = 1e-3 if args.step is None else args.step
        sweep = build_sweep(args, default_axes)
        outcome = run(path, sweep, args.out, scheduler=args.scheduler, scheduler_file=args.scheduler_file,
                      workers=args.workers, serial=args.serial, fresh=args.fresh, retry_failed=args.retry_failed,
                      progress=not args.no_progress, engine=engine)
    except (FmuError, ValueError, FileNotFoundError) as e:
        print(f"lamfin_sweep: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"lamfin_sweep: interrupted; the finished cases are in {args.out}/sweep.csv, "
              "and the same command resumes the sweep", file=sys.stderr)
        return 130
    elapsed = time.perf_counter() - start
    swept = sweep.swept_names()
    if len(outcome.rows) <= SUMMARY_ROWS:
        print(summary(outcome, swept, engine.FIGURES))
    elif outcome.failed:
        print(failures(outcome, swept))
    print(f"{len(outcome.rows)} case(s): {outcome.ran} run, {outcome.skipped} already done, "
          f"{outcome.failed} failed; {elapsed:.1f} s")
    print(f"table: {outcome.table}")
    if args.parquet:
        print(f"table: {write_parquet_table(outcome)}")
    if not args.no_plots and swept:
        title = f"laminated fin, PD servo, {sweep.t_end:g} s per case, whole cycles after the first"
        figures = FIGURES
        if args.swim:
            title, figures = swim.TITLE.format(t_end=sweep.t_end), swim.PLOTTED
        for path in plots.plot_sweep(outcome.rows, swept, sweep.axes is not None, args.out, title, figures):
            print(f"plot: {path}")
    return 0
