"""Fixtures of the sweep tool's tests: the built FMU, the package on sys.path, and a small
sweep (short cases, the chapter's servo) shared by the tests."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parents[1]
ROOT = PYTHON_DIR.parent
sys.path.insert(0, str(PYTHON_DIR))

from lamfin_sweep.design import grid  # noqa: E402
from lamfin_sweep.runner import Sweep  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path():
    """$LAMFIN_FMU, else target/fmu/LaminatedFin.fmu (built with fmu-build if missing)."""
    path = Path(os.environ.get("LAMFIN_FMU", ROOT / "target" / "fmu" / "LaminatedFin.fmu"))
    if not path.exists():
        cargo = os.environ.get("CARGO", shutil.which("cargo") or "cargo")
        subprocess.run([cargo, "run", "--release", "-p", "fmu-build"], cwd=ROOT, check=True)
    return path


@pytest.fixture
def small_sweep():
    """Six 1 s cases (the figures over the second cycle): a refused film (negative EI), the
    softest and the stiffest chapter film, at the chapter's +-10 deg and at +-5 deg."""
    return Sweep(grid({"EI_gfcm2": [-3.14, 3.14, 314.0], "amplitude_deg": [5.0, 10.0]}), {"K_D": 0.1}, t_end=1.0)
