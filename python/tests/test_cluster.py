"""The sweep on a Dask cluster run the way a cluster runs: a scheduler and two workers started
as separate processes on 127.0.0.1, with neither the sweep package nor the FMU on the workers'
paths (both are shipped); the sweep submitted through the command line's --scheduler. Its
table is the serial run's, byte for byte; and many sweeps on one scheduler leave the package
installed once, so that a worker killed and started again still serves cases."""

import json
import os
import subprocess
import sys
import time

import pytest
from distributed import Client

from conftest import PYTHON_DIR
from lamfin_sweep import cosim
from lamfin_sweep.design import grid
from lamfin_sweep.fmu import FmuFile
from lamfin_sweep.runner import Sweep, run
from lamfin_sweep.shipping import package_zip

START_TIMEOUT = 60  # s, for the scheduler file and the workers to appear


def start(args, cwd, log):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    with open(log, "w") as f:
        return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, env=env, stdout=f,
                                stderr=subprocess.STDOUT)


def stop(procs):
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


class Cluster:
    """A scheduler and workers started as processes in `directory`; `address` is the
    scheduler's."""

    def __init__(self, directory):
        self.directory = directory
        self.scheduler_file = directory / "scheduler.json"
        self.procs = {}
        self.address = None

    def start_scheduler(self):
        self.procs["scheduler"] = start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                         "--scheduler-file", str(self.scheduler_file)], self.directory,
                                        self.directory / "scheduler.log")
        wait_until(self.scheduler_file.exists, "no scheduler file", self.procs["scheduler"],
                   self.directory / "scheduler.log")
        self.address = json.loads(self.scheduler_file.read_text())["address"]

    def start_worker(self, name):
        """Start worker `name` (again), in a new directory of its own."""
        workdir = self.directory / name
        workdir.mkdir(exist_ok=True)
        log = self.directory / f"{name}.log"
        if log.exists():
            log.rename(log.with_suffix(f".{time.time_ns()}.log"))
        self.procs[name] = start(["worker", "--scheduler-file", str(self.scheduler_file), "--host", "127.0.0.1",
                                  "--nthreads", "1", "--no-dashboard", "--name", name,
                                  "--local-directory", str(workdir)], workdir, log)

    def kill_worker(self, name):
        """SIGKILL worker `name`, as a crash would; returns once the process is gone."""
        self.procs[name].kill()
        self.procs[name].wait()

    def stop(self):
        """The workers first: a worker whose scheduler is gone takes seconds to close."""
        stop([p for name, p in self.procs.items() if name != "scheduler"])
        stop([p for name, p in self.procs.items() if name == "scheduler"])


def wait_until(condition, what, proc=None, log=None, timeout=START_TIMEOUT):
    """Poll `condition` until it holds; fail with `what` (and the log of `proc` if it ended)."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc is None or proc.poll() is None, log.read_text() if log else what
        assert time.monotonic() < deadline, what
        time.sleep(0.1)


def worker_addresses(client):
    """{name: address} of the workers the scheduler knows."""
    return {w["name"]: address for address, w in client.scheduler_info(n_workers=-1)["workers"].items()}


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and 2 single-threaded workers, worker0 and worker1."""
    c = Cluster(tmp_path)
    try:
        c.start_scheduler()
        for name in ("worker0", "worker1"):
            c.start_worker(name)
        with Client(c.address, timeout=START_TIMEOUT) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT)
        yield c
    finally:
        c.stop()


def test_sweep_through_scheduler_equals_serial_run(fmu_path, small_sweep, cluster, tmp_path):
    assert cluster.address.startswith("tcp://127.0.0.1:")
    out = tmp_path / "cluster"
    cli = subprocess.run(
        [sys.executable, "-m", "lamfin_sweep", "--fmu", str(fmu_path), "--scheduler", cluster.address,
         "--grid", "EI_gfcm2=-3.14,3.14,314", "--grid", "amplitude_deg=5,10", "--set", "K_D=0.1",
         "--t-end", "1", "--out", str(out), "--no-progress"],
        cwd=PYTHON_DIR, capture_output=True, text=True, timeout=300,
    )
    print(cli.stdout)
    assert cli.returncode == 0, cli.stderr
    assert "6 case(s): 6 run, 0 already done, 2 failed" in cli.stdout
    serial = run(fmu_path, small_sweep, tmp_path / "serial", serial=True, progress=False)
    assert (out / "sweep.csv").read_bytes() == serial.table.read_bytes()
    for name in ("figures_vs_EI_gfcm2.png", "figures_vs_amplitude_deg.png", "heatmaps.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert f"plot: {out / name}" in cli.stdout

    with Client(cluster.address) as client:
        logs = client.get_worker_logs()
        ran = client.run(lambda: sorted(m for m in sys.modules if m.startswith("lamfin_sweep")))
    assert len(logs) == 2
    for modules in ran.values():
        assert "lamfin_sweep.cosim" in modules  # both workers ran cases


def package_plugins(client):
    """(scheduler plugins, worker plugins) of the scheduler whose names speak of lamfin_sweep."""
    on_scheduler, on_workers = client.run_on_scheduler(
        lambda dask_scheduler: (list(dask_scheduler.plugins), list(dask_scheduler.worker_plugins)))
    return [n for n in on_scheduler if "lamfin_sweep" in n], [n for n in on_workers if "lamfin_sweep" in n]


def test_worker_restarted_after_many_sweeps_serves_cases(fmu_path, cluster, tmp_path):
    """Each sweep used to add a plugin of the package (client.upload_file, under a random name);
    a worker that restarted installed all of them at once, racing, and could die on its first
    case. Five sweeps on one scheduler leave one plugin of the package, and a worker killed and
    started again runs a case, then a whole sweep. The plugin an earlier version of the tool
    left (client.upload_file's) is gone as well."""
    legacy = tmp_path / "lamfin_sweep.zip"
    legacy.write_bytes(package_zip())
    with Client(cluster.address, timeout=START_TIMEOUT) as client:
        client.upload_file(str(legacy))  # what the tool did before
    sweep = Sweep(grid({"EI_gfcm2": [3.14, 314.0]}), t_end=1.0)
    for i in range(5):
        outcome = run(fmu_path, sweep, tmp_path / f"sweep{i}", scheduler=cluster.address, progress=False)
        assert (outcome.ran, outcome.failed) == (2, 0)

    with Client(cluster.address, timeout=START_TIMEOUT) as client:
        on_scheduler, on_workers = package_plugins(client)
        assert len(on_scheduler) == 1 and on_workers == on_scheduler, (on_scheduler, on_workers)

        cluster.kill_worker("worker0")
        wait_until(lambda: "worker0" not in worker_addresses(client), "the scheduler kept the killed worker")
        cluster.start_worker("worker0")
        wait_until(lambda: "worker0" in worker_addresses(client), "the restarted worker did not register",
                   cluster.procs["worker0"], tmp_path / "worker0.log")
        address = worker_addresses(client)["worker0"]
        future = client.submit(cosim.run_case, FmuFile.read(fmu_path), {"EI_gfcm2": 31.4}, 1.0, 1e-3, "restarted",
                               workers=[address], allow_other_workers=False, pure=False)
        result = future.result(timeout=START_TIMEOUT)
        assert result["status"] == "ok", result["message"]
        assert worker_addresses(client).get("worker0") == address  # still there after its case
        assert package_plugins(client) == (on_scheduler, on_workers)

    after = run(fmu_path, sweep, tmp_path / "after", scheduler=cluster.address, progress=False)
    assert (after.ran, after.failed) == (2, 0)
