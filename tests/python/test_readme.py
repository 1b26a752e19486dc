"""The README cannot rot: its interface and parameter tables are the variable table's (the
generator's --check), every Python snippet runs as shown, and every `lamfin` command line in a
shell snippet runs (with the built binary, in a scratch folder). A shell snippet that cannot
run here (the set-up scripts themselves, which CI runs; a sweep that needs a Dask cluster) is
marked `<!-- not run by tests: why -->` just before it, and nothing else is skipped."""

import re
import subprocess
import sys

from conftest import ROOT, cargo

README = (ROOT / "README.md").read_text()
BLOCK = re.compile(r"(<!-- not run by tests: [^>]*-->\n)?```(\w*)\n(.*?)```", re.S)
BLOCKS = [(bool(m.group(1)), m.group(2), m.group(3)) for m in BLOCK.finditer(README)]
LAMFIN = "cargo run --release --bin lamfin --"


def test_tables_are_current():
    subprocess.run([sys.executable, str(ROOT / "scripts" / "readme_tables.py"), "--check"], check=True)


def test_python_snippets_run(fmu_path):
    snippets = [code for skipped, lang, code in BLOCKS if lang == "python" and not skipped]
    assert len(snippets) >= 3
    for code in snippets:
        done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, f"snippet failed:\n{code}\n{done.stderr}"
        assert done.stdout.strip(), f"snippet printed nothing:\n{code}"


def test_shell_snippets_run_or_say_why_not(tmp_path):
    binary = ROOT / "target" / "release" / "lamfin"
    subprocess.run([cargo(), "build", "--release", "-q", "--bin", "lamfin"], cwd=ROOT, check=True)
    ran = 0
    for skipped, lang, code in BLOCKS:
        if lang != "sh" or skipped:
            continue
        for line in code.splitlines():
            command = line.split("#")[0].strip()
            if not command:
                continue
            assert command.startswith(LAMFIN), f"unmarked shell snippet line that the test cannot run: {line!r}"
            done = subprocess.run(str(binary) + command[len(LAMFIN):], shell=True, cwd=tmp_path,
                                  capture_output=True, text=True, timeout=300)
            assert done.returncode == 0, f"{command}\n{done.stderr}"
            ran += 1
    assert ran >= 4
