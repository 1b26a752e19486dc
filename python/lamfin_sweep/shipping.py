"""This package shipped to an existing Dask cluster once per content, not once per sweep.

The package's sources go as one zip with fixed timestamps, so that its bytes, and their hash,
depend on the sources alone. Plugins named after that hash install it on the scheduler (which
unpickles the cases' tasks) and on every worker, present and future; a sweep registers them
unless the scheduler holds them already and removes every other lamfin_sweep plugin (other
versions, and those client.upload_file left under random names). A worker that (re)starts
therefore installs exactly one version, instead of all the versions of all the sweeps that
came before at once.

The plugins are pickled by value (cloudpickle), so that the scheduler and the workers need not
have this package to run the plugins that install it; the module imports nothing of it.
"""

import contextlib
import hashlib
import importlib
import io
import os
import sys
import zipfile
from pathlib import Path

import cloudpickle
from distributed.diagnostics.plugin import SchedulerPlugin, WorkerPlugin

PACKAGE = "lamfin_sweep"
PACKAGE_DIR = Path(__file__).resolve().parent
ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # every member's timestamp: the zip's bytes are the sources'


def package_zip(directory=PACKAGE_DIR):
    """The package's sources (directory/*.py) as the bytes of a zip holding lamfin_sweep/*.py."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        for source in sorted(Path(directory).glob("*.py")):
            z.writestr(zipfile.ZipInfo(f"{PACKAGE}/{source.name}", ZIP_TIME), source.read_bytes())
    return buffer.getvalue()


def plugin_name(data):
    """The plugins' name for the zip `data`: the package's name and the zip's hash."""
    return f"{PACKAGE}-{hashlib.sha256(data).hexdigest()[:16]}"


def is_package_plugin(name):
    """Whether a plugin name is one of this package's: ours, or client.upload_file's
    ('<directory>/lamfin_sweep.zip<uuid>')."""
    return os.path.basename(name).startswith(PACKAGE)


def install(data, directory):
    """Write the zip into `directory` under its hashed name and import the package from it,
    after dropping the modules and the sys.path entries of any other version (a reload would
    renew the package's __init__ only, not its modules)."""
    path = Path(directory) / f"{plugin_name(data)}.zip"
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    sys.path[:] = [p for p in sys.path if not (os.path.basename(p).startswith(PACKAGE) and p.endswith(".zip"))]
    for module in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
        del sys.modules[module]
    sys.path.insert(0, str(path))
    importlib.invalidate_caches()
    importlib.import_module(PACKAGE)
    return path


class WorkerPackage(WorkerPlugin):
    """Installs the zip `data` on each worker, into the worker's local directory."""

    idempotent = True  # a plugin of this name is this content: registered once per scheduler

    def __init__(self, data):
        self.data = data
        self.name = plugin_name(data)

    def setup(self, worker):
        install(self.data, worker.local_directory)


class SchedulerPackage(SchedulerPlugin):
    """Installs the zip `data` on the scheduler, into its local directory."""

    idempotent = True

    def __init__(self, data):
        self.data = data
        self.name = plugin_name(data)

    async def start(self, scheduler):
        install(self.data, scheduler.local_directory)


def _plugin_names(dask_scheduler):
    """(scheduler plugins, worker plugins) by name, run on the scheduler."""
    return list(dask_scheduler.plugins), list(dask_scheduler.worker_plugins)


def package_plugins(client):
    """(scheduler plugins, worker plugins): the names of this package's plugins that the
    scheduler behind `client` holds."""
    on_scheduler, on_workers = client.run_on_scheduler(_plugin_names)
    return [n for n in on_scheduler if is_package_plugin(n)], [n for n in on_workers if is_package_plugin(n)]


def ship(client, data=None):
    """Install this package (or the zip `data`) on the cluster behind `client`, once: the
    plugins of its content are registered unless already there, every other lamfin_sweep
    plugin is removed. Returns the plugins' name."""
    data = package_zip() if data is None else data
    name = plugin_name(data)
    client.register_plugin(SchedulerPackage(data), name=name)
    client.register_plugin(WorkerPackage(data), name=name)
    on_scheduler, on_workers = package_plugins(client)
    for old in on_scheduler:
        if old != name:
            _remove(client.unregister_scheduler_plugin, old)
    for old in on_workers:
        if old != name:
            _remove(client.unregister_worker_plugin, old)
    return name


def _remove(unregister, name):
    """Unregister a plugin; one that another sweep removed meanwhile is gone all the same."""
    with contextlib.suppress(ValueError):
        unregister(name)


# Last, once everything above is defined: what this module defines is pickled by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])
