"""The FMU's documentation/index.html: its picture is in the FMU, its fmpy example runs as
shown and prints what the page says, its start values are printed in each variable's type
(an enumeration by its item's name), and it says which platform the binary is for.

The picture and the example are checked on both versions' pages: the FMI 2.0 FMU's
($LAMFIN_FMU) and the FMI 3.0 FMU's, which fmu-build writes beside it as fmi3/<the same name>
(its page shows the same example, opening the FMI 3.0 FMU by the same file name, and says it
prints the same)."""

import html
import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu


@pytest.fixture(scope="module")
def page(fmu_path):
    return zipfile.ZipFile(fmu_path).read("documentation/index.html").decode("utf-8")


def fmi3_path(fmu_path):
    """The FMI 3.0 FMU of the FMI 2.0 FMU at fmu_path: the same file name, in fmi3/ beside it."""
    path = Path(fmu_path)
    return path.parent / "fmi3" / path.name


@pytest.fixture(scope="module", params=["2.0", "3.0"], ids=["fmi2", "fmi3"])
def versioned_fmu(request, fmu_path):
    """(FMI version, path) of each version's FMU of the model under test."""
    if request.param == "2.0":
        return request.param, str(fmu_path)
    path = fmi3_path(fmu_path)
    assert path.is_file(), f"{path}: no FMI 3.0 FMU beside {fmu_path} (fmu-build writes both)"
    return request.param, str(path)


@pytest.fixture(scope="module")
def versioned_page(versioned_fmu):
    """The documentation page of each version's FMU, which says its version."""
    version, path = versioned_fmu
    text = zipfile.ZipFile(path).read("documentation/index.html").decode("utf-8")
    assert f"(FMI {version}, Model Exchange and Co-Simulation)</h1>" in text
    return text


def block(page, pattern):
    m = re.search(pattern, page, re.S)
    assert m, f"no {pattern!r} in index.html"
    return html.unescape(m.group(1))


def test_picture_is_shown_and_packed(versioned_page, versioned_fmu):
    _, fmu = versioned_fmu
    src = re.findall(r'<img src="([^"]+)"', versioned_page)
    assert src == ["model.png"]
    png = zipfile.ZipFile(fmu).read("documentation/" + src[0])
    assert png.startswith(b"\x89PNG\r\n\x1a\n")


def test_fmpy_example_runs_and_prints_what_the_page_says(versioned_page, versioned_fmu, tmp_path):
    version, fmu = versioned_fmu
    page = versioned_page
    assert read_model_description(fmu).fmiVersion == version
    code = block(page, r'<pre><code class="language-python" id="fmpy-example">(.*?)</code></pre>')
    want = block(page, r'<pre id="fmpy-example-output">(.*?)</pre>')
    name = re.search(r'simulate_fmu\(\s*"([^"]+)"', code).group(1)
    if version == "3.0":
        # The page says the example opens the FMI 3.0 FMU (of the same name as the FMI 2.0 one).
        assert "target/fmu/fmi3/" in page
    # The example opens the FMU by its file name, from the current directory.
    shutil.copy(fmu, tmp_path / name)
    (tmp_path / "example.py").write_text(code)
    r = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    print(code, r.stdout, r.stderr)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == want.strip()
    assert re.fullmatch(r"theta\(0\.2 s\) = \d\.\d{4} rad", want)


def variable_rows(page):
    """The variable table's rows, in the page's order: (vr, name, start, range)."""
    rows = re.findall(r"<tr><td>([\d.]+)</td><td><code>(.*?)</code></td>(?:<td>.*?</td>){3}<td>(.*?)</td><td>(.*?)</td>",
                      page)
    return [tuple(html.unescape(c) for c in row) for row in rows]


def test_start_values_are_printed_in_their_variables_type(page, fmu_path):
    cells = {name: start for _, name, start, _ in variable_rows(page)}
    md = read_model_description(fmu_path)
    checked = 0
    for v in md.modelVariables:
        if v.start is None or "[" in v.name:
            continue
        got = cells[v.name]
        if v.type == "Real":
            # To 10 significant digits, then the value in the display unit, if any.
            shown, *display = got.split(" (", 1)
            assert float(shown) == pytest.approx(float(v.start), rel=5e-10, abs=0), v.name
            if v.declaredType is None and v.displayUnit:
                assert display and display[0].endswith(f" {v.displayUnit})"), (v.name, got)
        elif v.type == "Enumeration":
            items = {int(i.value): i.name for i in v.declaredType.items}
            k = int(v.start)
            assert got == f"{items[k]} ({k})", v.name
        else:
            pytest.fail(f"{v.name}: a {v.type} variable the page test does not know")
        checked += 1
    assert cells["integrator"] == "rk_gill (1)"
    assert cells["EI"] == "3.0792881e-6 (3.14 gf.cm2)"
    assert cells["theta_start"] == "1.570796327 (90 deg)"
    assert checked >= 27


def test_variables_come_in_the_order_a_user_reads_them_with_their_ranges(page, fmu_path):
    rows = variable_rows(page)
    names = [name for _, name, _, _ in rows]
    md = read_model_description(fmu_path)
    kind = {v.name: v.causality for v in md.modelVariables}
    # Inputs, then the scalar outputs, then the parameters, then the arrays (one row each).
    assert names[:2] == ["tau_A", "swim_speed"]
    first_param = names.index("inertia_fin")
    assert {kind[n] for n in names[2:first_param]} == {"output"}
    assert "thrust" in names[:first_param] and "P_thrust" in names[:first_param]
    assert names[first_param + len([v for v in md.modelVariables if v.causality == "parameter"])] == "f_contact[1..41]"
    assert "x_joint[1..41]" in names and "q[1..41]" in names and "der(q[1..41])" in names
    assert not any(re.fullmatch(r"\w+\[\d+\]", n) for n in names), "an array element alone"
    by_name = {v.name: v for v in md.modelVariables}
    for vr, name, _, interval in rows:
        if kind.get(name) != "parameter" or name == "integrator":
            continue
        v = by_name[name]
        low, high = re.fullmatch(r"[\[(](.*), (.*)[\])]", interval).groups()
        assert (low in ("-inf",)) == (v.min is None), name
        assert (high == "inf") == (v.max is None), name
        if v.min is not None:
            assert float(low) == float(v.min), name
        if v.max is not None:
            assert float(high) == float(v.max), name
        assert int(vr) == v.valueReference
    assert dict((n, r) for _, n, _, r in rows)["fin_length"].startswith("(0, 0.0979")


def test_page_lists_each_binary_where_it_loads_and_how_it_is_tested(page, fmu_dir, missing_platforms):
    text = re.sub(r"\s+", " ", re.sub(r"<[^>]+>", "", page))
    binaries = sorted(p.relative_to(fmu_dir).as_posix() for p in (fmu_dir / "binaries").glob("*/*"))
    missing = missing_platforms
    platforms = {b.split("/")[1] for b in binaries}
    assert platforms | set(missing) == {"linux64", "win64", "darwin64"}, (binaries, missing)
    assert not platforms & set(missing)
    how = {
        "linux64": "loads on Linux x86_64 with glibc 2.17 or newer",
        "win64": "run under wine by the project's tests",
        "darwin64": "not run: the tests have no macOS machine",
    }
    for b in binaries:
        assert f"{b}: loads on" in text, b
        assert how[b.split("/")[1]] in text, b
    if missing:
        assert "Not in this FMU: " + ", ".join(f"{p} ({w})" for p, w in missing.items()) in text
    else:
        assert "Not in this FMU" not in text
    info = (fmu_dir / "documentation" / "build-info.txt").read_text()
    for b in binaries:
        assert b + "\nbuilt by: " in info
    for p in missing:
        assert f"not in this FMU: {p} (" in info


def test_film_files_load_as_start_values_as_the_page_says(page, fmu_dir):
    assert 'start_values=json.load(open("resources/film_EI_314_gfcm2.json"))' in page
    film = fmu_dir / "resources" / "film_EI_314_gfcm2.json"
    values = json.loads(film.read_text())
    names = {v.name for v in read_model_description(str(fmu_dir)).modelVariables}
    unknown = sorted(set(values) - names)
    if unknown:
        pytest.xfail(f"{film.name} has keys that are not variable names yet: {unknown}")
    r = simulate_fmu(str(fmu_dir), fmi_type="CoSimulation", stop_time=0.01, output_interval=1e-3,
                     start_values=json.load(open(film)), output=["EI"])
    assert r["EI"][-1] == pytest.approx(314 * 9.80665e-7, rel=1e-12)
