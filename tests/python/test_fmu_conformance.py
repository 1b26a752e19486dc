"""Conformance of the packaged FMU: fmpy's validation, fmu-manipulation-toolbox's check, and
what neither checks (duplicate value references, GUID consistency with the binary, the number
of event indicators)."""

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from ctypes import POINTER, c_double

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]


def xml_root(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def test_zip_layout(fmu_path, missing_platforms):
    names = set(zipfile.ZipFile(fmu_path).namelist())
    # Each platform's binary, unless fmu-build said it left the platform out (no cross tools).
    for platform, ext in [("win64", "dll"), ("darwin64", "dylib")]:
        if platform not in missing_platforms:
            assert f"binaries/{platform}/LaminatedFin.{ext}" in names
    for required in [
        "modelDescription.xml",
        "binaries/linux64/LaminatedFin.so",
        "documentation/index.html",
        "documentation/model.png",
        "resources/refinement.json",
        "resources/film_EI_3.14_gfcm2.json",
        "resources/film_EI_31.4_gfcm2.json",
        "resources/film_EI_314_gfcm2.json",
    ]:
        assert required in names


def test_fmpy_validation_reports_nothing(fmu_path):
    problems = validate_fmu(fmu_path)
    print("fmpy validate_fmu:", problems)
    assert problems == []


def test_fmutool_check_passes(fmu_path):
    exe = shutil.which("fmutool") or str(Path(sys.executable).parent / "fmutool")
    r = subprocess.run([exe, "-input", fmu_path, "-check"], capture_output=True, text=True)
    out = r.stdout + r.stderr
    print(out)
    assert r.returncode == 0, out
    assert "seems to be compliant with FMI-2.0" in out
    assert "No semantic error" in out
    assert "ERROR" not in out


def test_value_references_are_unique(fmu_path):
    root = xml_root(fmu_path)
    vrs = [int(v.get("valueReference")) for v in root.iter("ScalarVariable")]
    names = [v.get("name") for v in root.iter("ScalarVariable")]
    assert len(vrs) == len(set(vrs)), "duplicate value references"
    assert len(names) == len(set(names)), "duplicate names"


def test_committed_model_description_is_the_packaged_one(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        packaged = z.read("modelDescription.xml").decode()
    committed = (ROOT / "modelDescription" / "modelDescription.xml").read_text()
    assert packaged == committed


def test_guid_matches_the_binary(fmu_path, fmu_dir):
    md = read_model_description(fmu_path)
    guid = xml_root(fmu_path).get("guid")
    assert md.guid == guid and len(guid) == 38
    ok = FMU2Slave(guid=guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin", instanceName="ok")
    ok.instantiate()
    ok.freeInstance()
    wrong = guid[:-2] + ("0" if guid[-2] != "0" else "1") + "}"
    bad = FMU2Slave(guid=wrong, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin", instanceName="bad")
    with pytest.raises(Exception):
        bad.instantiate()


def test_number_of_event_indicators(fmu_path, fmu_dir):
    md = read_model_description(fmu_path)
    joints = [v for v in md.modelVariables if v.name.startswith("f_contact[")]
    assert md.numberOfEventIndicators == len(joints) == 41
    states = [v for v in md.modelVariables if v.name.startswith("der(")]
    # theta, omega, the 41 film angles, and the nine works W_* (whose derivatives are the powers).
    assert len(md.derivatives) == len(states) == 43 + 9
    assert [d.variable.name for d in md.derivatives][43:] == [f"der(W_{n})" for n in (
        "actuator", "joint_damping", "contact_damping", "drag", "inertia_change", "closure", "stored", "thrust",
        "wake")]
    fmu = FMU2Model(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin", instanceName="ei")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    z = np.zeros(41)
    fmu.getEventIndicators(z.ctypes.data_as(POINTER(c_double)), 41)
    assert np.all(np.isfinite(z))
    # At rest the film does not touch the fin: every penetration is negative.
    assert np.all(z < 0)
    with pytest.raises(Exception):
        fmu.getEventIndicators(z.ctypes.data_as(POINTER(c_double)), 40)
    fmu.freeInstance()


def test_model_structure_dependencies(fmu_path):
    md = read_model_description(fmu_path)
    by_name = {v.name: v for v in md.modelVariables}
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs + md.derivatives}
    assert deps["der(theta)"] == {"omega"}
    assert "tau_A" in deps["der(omega)"] and "theta" in deps["der(omega)"]
    assert deps["tau_applied"] == {"tau_A"}
    assert deps["x_joint[1]"] == set()  # R1 is fixed
    assert deps["x_joint[2]"] == {"q[1]"}
    assert "tau_A" not in deps["der(q[5])"]
    assert by_name["EI"].unit == "N.m2" and by_name["EI"].displayUnit == "gf.cm2"
    assert by_name["tau_max"].start == "0.0588" or float(by_name["tau_max"].start) == 0.0588
