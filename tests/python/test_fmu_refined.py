"""fmu-build --refine 2: a finer film is a separate FMU with its own variable count and GUID
(and resources/refinement.json saying m = 2), the same binary as the default one; it validates
and runs like the default one."""

import json
import subprocess
import zipfile
import xml.etree.ElementTree as ET

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ROOT, cargo


@pytest.fixture(scope="module")
def refined(tmp_path_factory):
    out = tmp_path_factory.mktemp("m2") / "LaminatedFin_m2.fmu"
    subprocess.run([cargo(), "run", "--release", "-q", "-p", "fmu-build", "--", "--refine", "2", "--out", str(out)],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return str(out)


def test_refined_fmu_validates_and_runs(refined, fmu_path):
    assert validate_fmu(refined) == []
    md = read_model_description(refined)
    assert md.numberOfEventIndicators == 81
    assert len(md.derivatives) == 83 + 9  # the plant's states and the nine works
    assert md.guid != read_model_description(fmu_path).guid
    vrs = [int(v.get("valueReference")) for v in
           ET.fromstring(zipfile.ZipFile(refined).read("modelDescription.xml")).iter("ScalarVariable")]
    assert len(vrs) == len(set(vrs))
    # Every platform's binary is the very same file in the FMUs of every m.
    binaries = [n for n in zipfile.ZipFile(fmu_path).namelist() if n.startswith("binaries/")]
    assert "binaries/linux64/LaminatedFin.so" in binaries
    for b in binaries:
        assert zipfile.ZipFile(refined).read(b) == zipfile.ZipFile(fmu_path).read(b), b
    assert json.loads(zipfile.ZipFile(refined).read("resources/refinement.json")) == {"refine": 2}
    assert json.loads(zipfile.ZipFile(fmu_path).read("resources/refinement.json")) == {"refine": 1}
    r = simulate_fmu(refined, fmi_type="CoSimulation", stop_time=0.1, output_interval=1e-3,
                     start_values={"tau_A": 0.02}, output=["theta", "f_contact[81]", "closure_residual"])
    coarse = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=0.1, output_interval=1e-3,
                          start_values={"tau_A": 0.02}, output=["theta"])
    # The same fin under the same torque: the film's resolution changes theta only a little.
    assert abs(r["theta"][-1] - coarse["theta"][-1]) < 1e-3
    assert r["theta"][-1] > 1.6
    assert max(r["closure_residual"]) < 1e-8
