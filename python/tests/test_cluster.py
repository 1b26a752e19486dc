"""The sweep on a Dask cluster run the way a cluster runs: a scheduler and two workers started
as separate processes on 127.0.0.1, with neither the sweep package nor the FMU on the workers'
paths (both are shipped); the sweep submitted through the command line's --scheduler. Its
table is the serial run's, byte for byte."""

import json
import os
import subprocess
import sys
import time

import pytest
from distributed import Client

from conftest import PYTHON_DIR
from lamfin_sweep.runner import run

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


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, scheduler file) of a scheduler and 2 single-threaded workers."""
    sched_file = tmp_path / "scheduler.json"
    procs = [start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                    "--scheduler-file", str(sched_file)], tmp_path, tmp_path / "scheduler.log")]
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while not sched_file.exists():
            assert procs[0].poll() is None, (tmp_path / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "no scheduler file"
            time.sleep(0.1)
        for i in range(2):
            workdir = tmp_path / f"worker{i}"
            workdir.mkdir()
            procs.append(start(["worker", "--scheduler-file", str(sched_file), "--host", "127.0.0.1",
                                "--nthreads", "1", "--no-dashboard", "--name", f"worker{i}",
                                "--local-directory", str(workdir)], workdir, tmp_path / f"worker{i}.log"))
        with Client(scheduler_file=str(sched_file), timeout=START_TIMEOUT) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT)
        yield json.loads(sched_file.read_text())["address"]
    finally:
        stop(procs)


def test_sweep_through_scheduler_equals_serial_run(fmu_path, small_sweep, cluster, tmp_path):
    assert cluster.startswith("tcp://127.0.0.1:")
    out = tmp_path / "cluster"
    cli = subprocess.run(
        [sys.executable, "-m", "lamfin_sweep", "--fmu", str(fmu_path), "--scheduler", cluster,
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

    with Client(cluster) as client:
        logs = client.get_worker_logs()
        ran = client.run(lambda: sorted(m for m in sys.modules if m.startswith("lamfin_sweep")))
    assert len(logs) == 2
    for modules in ran.values():
        assert "lamfin_sweep.cosim" in modules  # both workers ran cases
