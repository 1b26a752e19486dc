"""Running a sweep: plan the cases, skip those the table already holds, run the rest serially,
on a local Dask cluster (all cores) or on an existing Dask cluster, append each row as it
arrives, and write the table in case order at the end."""

import os
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from . import cosim, design
from .fmu import FmuFile
from .table import Table, columns, write_parquet

@dataclass
class Sweep:
    """What to run: the points (each a {name: value}), settings shared by all cases, the
    horizon and the servo's sample step; `axes` is the grid's {name: values}, None for a
    Latin hypercube."""

    points: list
    fixed: dict = field(default_factory=dict)
    t_end: float = 3.0
    step: float = 1e-3
    axes: dict = None

    def parameter_names(self):
        swept = list(dict.fromkeys(n for p in self.points for n in p))
        return swept + [n for n in self.fixed if n not in swept]

    def swept_names(self):
        names = self.parameter_names()
        return [n for n in names if len({p.get(n, self.fixed.get(n)) for p in self.points}) > 1]


@dataclass
class Outcome:
    table: Path
    rows: list
    header: list  # the columns, as the rows' keys
    ran: int
    skipped: int
    failed: int
    units: dict = field(default_factory=dict)  # column -> its unit ("" or absent: none)


def serial_results(fmu_file, todo, t_end, step, engine=cosim):
    """(case, result) for each case, one after the other in this process."""
    for case in todo:
        yield case, engine.run_case(fmu_file, case.params, t_end, step, f"case-{case.index}")


def dask_results(client, fmu_file, todo, t_end, step, engine=cosim):
    """(case, result) as the cluster behind `client` finishes them. The FMU's bytes go to
    every worker once; a case whose worker died (the FMU crashed the process) is a failed case."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    shipped = client.scatter(fmu_file, broadcast=True)
    futures = {
        client.submit(engine.run_case, shipped, c.params, t_end, step, f"case-{c.index}", pure=False): c for c in todo
    }
    try:
        for future in as_completed(futures):
            case = futures.pop(future)
            if future.status == "error" and isinstance(future.exception(), KilledWorker):
                yield case, engine.failed_result(f"worker died running the case: {future.exception()}")
            else:
                yield case, future.result()
    finally:
        client.cancel(list(futures))


def run(fmu_path, sweep, out_dir, *, scheduler=None, scheduler_file=None, workers=None, serial=False,
        fresh=False, retry_failed=False, progress=True, log=print, engine=cosim):
    """Run `sweep` on the FMU at `fmu_path` into out_dir/sweep.csv. Cases already in that table
    (same parameters, horizon, step and FMU) are not run again unless `fresh`; with
    `retry_failed`, those of them that failed are. `engine` runs the cases: cosim (the fin
    under the servo) or swim (the coupled swimmer; fmu_path is then an .ssp)."""
    fmu_file = FmuFile.read(fmu_path)
    variables = engine.inspect(fmu_file)
    names = sweep.parameter_names()
    engine.check_names(names, variables)
    header = columns(names, engine.FIGURES)
    if len(set(header)) < len(header):
        raise ValueError(f"a parameter name is also a column of the table: {', '.join(names)}")
    units = {**{n: engine.unit(n, variables) for n in names}, **engine.FIGURES}
    for point in sweep.points:
        engine.check_case({**sweep.fixed, **point}, sweep.t_end, sweep.step, variables)
    cases = design.cases(sweep.points, sweep.fixed, sweep.t_end, sweep.step, fmu_file.sha256)

    table = Table(Path(out_dir) / "sweep.csv", header, units)
    planned = {c.key for c in cases}
    done = {}
    if not fresh:
        rows, discarded = table.read()
        done = {r["key"]: r for r in rows if r["key"] in planned}
        foreign = discarded + len(rows) - len(done)
        if foreign:
            log(f"{table.path}: {foreign} row(s) of another sweep or cut short, dropped")
        if retry_failed:
            retried = [key for key, r in done.items() if r["status"] != "ok"]
            for key in retried:
                del done[key]
            log(f"retrying: {len(retried)} failed case(s) of {table.path}")
    table.write(sorted(done.values(), key=lambda r: r["case"]))
    todo = list({c.key: c for c in cases if c.key not in done}.values())
    skipped = len(planned) - len(todo)
    if skipped:
        log(f"resuming: {skipped} of {len(planned)} case(s) already in {table.path}")

    def record(results):
        with tqdm(total=len(planned), initial=skipped, unit="case", disable=not progress) as bar:
            for case, result in results:
                row = {"case": case.index, "key": case.key, **case.params, **result}
                table.append(row)
                done[case.key] = row
                bar.update()

    if todo and serial:
        record(serial_results(fmu_file, todo, sweep.t_end, sweep.step, engine))
    elif todo and (scheduler or scheduler_file):
        from distributed import Client

        from .shipping import ship

        with Client(scheduler, scheduler_file=scheduler_file) as client:
            ship(client)  # the workers need not have this package installed
            record(dask_results(client, fmu_file, todo, sweep.t_end, sweep.step, engine))
    elif todo:
        from distributed import Client, LocalCluster

        n = workers or os.cpu_count()
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            record(dask_results(client, fmu_file, todo, sweep.t_end, sweep.step, engine))

    rows = [{**done[c.key], "case": c.index} for c in cases]
    table.write(rows)
    failed = sum(r["status"] != "ok" for r in rows)
    return Outcome(table.path, rows, header, len(todo), skipped, failed, units)


def write_parquet_table(outcome):
    path = outcome.table.with_suffix(".parquet")
    write_parquet(path, Table(outcome.table, outcome.header, outcome.units), outcome.rows)
    return path
