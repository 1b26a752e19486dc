"""Fixtures of the fmpy tests: the built FMU (on disk, as shipped) and the physics library's
own run of the chapter's experiment (the reference), both made by the project's Rust tools."""

import json
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FMU_DEFAULT = ROOT / "target" / "fmu" / "LaminatedFin.fmu"


def cargo():
    return os.environ.get("CARGO", shutil.which("cargo") or "cargo")


@pytest.fixture(scope="session")
def fmu_path():
    """The .fmu under test: $LAMFIN_FMU, else target/fmu/LaminatedFin.fmu (built if missing)."""
    path = Path(os.environ.get("LAMFIN_FMU", FMU_DEFAULT))
    if not path.exists():
        subprocess.run([cargo(), "run", "--release", "-p", "fmu-build"], cwd=ROOT, check=True)
    assert path.exists(), f"{path} was not built"
    return str(path)


@pytest.fixture(scope="session")
def missing_platforms(fmu_path):
    """The platforms fmu-build left out of the FMU (its missing-platforms.txt beside it): the
    platform -> why, and the command that brings it."""
    listing = Path(fmu_path).with_name("missing-platforms.txt")
    if not listing.is_file():
        return {}
    lines = [l.split(":", 1) for l in listing.read_text().splitlines() if l.strip()]
    return {p.strip(): why.strip() for p, why in lines}


@pytest.fixture(scope="session")
def fmu_dir(fmu_path, tmp_path_factory):
    """The FMU unpacked (for its resources and its modelDescription.xml)."""
    d = tmp_path_factory.mktemp("fmu")
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(d)
    return d


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """The chapter's experiment run by the physics library (fmu-reference), per film."""
    out = tmp_path_factory.mktemp("ref") / "reference.json"
    subprocess.run(
        [cargo(), "run", "--release", "-q", "-p", "fmu-build", "--bin", "fmu-reference", "--", str(out)],
        cwd=ROOT,
        check=True,
    )
    return json.loads(out.read_text())["films"]


FIGURES = []


@pytest.fixture
def figures(request):
    """Records a line of figures a test measured (agreement, errors, counts): the session ends
    with them, under "figures the tests measured", while a passing test's other output (the
    FMU's expected error logs, fmpy's warnings) stays hidden. A failing test shows both."""

    def record(*parts):
        FIGURES.append((request.node.nodeid, " ".join(str(p) for p in parts)))

    return record


def pytest_terminal_summary(terminalreporter):
    if FIGURES:
        terminalreporter.section("figures the tests measured")
        for nodeid, line in FIGURES:
            terminalreporter.write_line(f"{nodeid.split('::', 1)[-1]}: {line}")
