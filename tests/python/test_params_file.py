"""The parameter file is a dictionary of FMU start values: the file `lamfin params` prints, and
each of the FMU's own resources/film_EI_*.json, go to fmpy's simulate_fmu as they stand
(`start_values=json.load(open(FILE))`), every key set (fmpy's validate refuses a start value it
could not set), and the values take effect."""

import json
import math
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import ROOT, cargo

GF_CM2 = 9.80665e-7  # N m^2 per gf cm^2
STOP = 0.02


def lamfin_params():
    out = subprocess.run([cargo(), "run", "--release", "-q", "--bin", "lamfin", "--", "params"],
                         cwd=ROOT, check=True, capture_output=True, text=True)
    return out.stdout


@pytest.fixture(scope="module")
def params_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("params") / "params.json"
    path.write_text(lamfin_params())
    return path


def simulate(fmu_path, start_values, fmi_type="CoSimulation", output=("theta", "I_F")):
    return simulate_fmu(fmu_path, fmi_type=fmi_type, stop_time=STOP, output_interval=1e-3,
                        start_values=start_values, output=list(output), validate=True)


def test_every_key_of_the_file_is_an_fmu_parameter(fmu_path, params_file):
    params = json.load(open(params_file))
    md = read_model_description(fmu_path)
    by_name = {v.name: v for v in md.modelVariables}
    for key, value in params.items():
        assert key in by_name, f"{key} is not a variable of the FMU"
        v = by_name[key]
        assert v.causality == "parameter", f"{key}: causality {v.causality}"
        assert float(v.start) == pytest.approx(value, rel=1e-15, abs=0), key
    # The enumeration is given by its value, as fmpy's int() conversion needs it.
    assert by_name["integrator"].type == "Enumeration"
    assert params["integrator"] == 1
    # The old names of the first format are gone.
    assert "ei" not in params and "dt" not in params


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_lamfin_params_file_simulates_as_start_values(fmu_path, params_file, fmi_type):
    result = simulate(fmu_path, json.load(open(params_file)), fmi_type)
    assert result["time"][-1] == pytest.approx(STOP)
    assert np.all(np.isfinite(result["theta"])) and np.all(result["I_F"] > 0)


def test_the_values_of_the_file_take_effect(fmu_path, params_file, tmp_path):
    params = json.load(open(params_file))
    params["theta_start"] = math.pi / 2 + 0.05  # a fixed parameter: the initial fin angle
    params["integrator"] = 3  # dopri5
    params["EI"] = 31.4 * GF_CM2
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(params))
    result = simulate(fmu_path, json.load(open(edited)), output=("theta", "EI", "integrator"))
    # theta_start is the initial state: the file's value, not the FMU's default start.
    assert result["theta"][0] == params["theta_start"]
    assert result["EI"][0] == params["EI"]
    assert result["integrator"][0] == 3


def test_the_fmus_resource_files_simulate_as_start_values(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = sorted(n for n in z.namelist() if n.startswith("resources/film_EI_") and n.endswith(".json"))
        files = {n: json.loads(z.read(n)) for n in names}
    assert len(files) == 3, names
    for name, params in files.items():
        ei_gfcm2 = float(name.removeprefix("resources/film_EI_").removesuffix("_gfcm2.json"))
        result = simulate(fmu_path, params, output=("theta", "EI"))
        assert result["EI"][0] == pytest.approx(ei_gfcm2 * GF_CM2, rel=1e-12), name
        assert np.all(np.isfinite(result["theta"])), name
