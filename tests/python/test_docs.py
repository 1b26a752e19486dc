"""The documentation cannot rot. On the README and every page of docs/:

- the FMU's interface and parameter tables are the variable table's (the generator's --check);
- every Python snippet runs from the repository root as shown, and prints exactly the text
  block that follows it (its expected output);
- every `lamfin` command line of a shell snippet runs (with the built binary, in a scratch
  folder);
- every relative link resolves to a file of the repository, and no tracked file points outside
  the repository.

A snippet that cannot run here (the set-up scripts themselves, which CI runs; a sweep that needs
a Dask cluster) is marked `<!-- not run by tests: why -->` just before it, and nothing else is
skipped."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, cargo

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "python" / "README.md"]
BLOCK = re.compile(r"(<!-- not run by tests: [^>]*-->\n)?```(\w*)\n(.*?)```\n", re.S)
LAMFIN = "cargo run --release --bin lamfin --"


def blocks(page):
    """(skipped, language, code, expected output or None) of each fenced block of a page. The
    expected output of a Python block is a `text` block that follows it after one blank line."""
    text = page.read_text()
    found = [(m.start(), m.end(), bool(m.group(1)), m.group(2), m.group(3)) for m in BLOCK.finditer(text)]
    out = []
    for i, (_, end, skipped, lang, code) in enumerate(found):
        expected = None
        if lang == "python" and i + 1 < len(found):
            start, _, _, next_lang, next_code = found[i + 1]
            if next_lang == "text" and text[end:start] == "\n":
                expected = next_code
        out.append((skipped, lang, code, expected))
    return out


SNIPPETS = [(page, code, expected) for page in PAGES for skipped, lang, code, expected in blocks(page)
            if lang == "python" and not skipped]


def test_tables_are_current():
    subprocess.run([sys.executable, str(ROOT / "scripts" / "doc_tables.py"), "--check"], check=True)


def test_the_pages_hold_snippets():
    assert len(SNIPPETS) >= 4


@pytest.mark.parametrize("page, code, expected", SNIPPETS,
                         ids=[f"{p.relative_to(ROOT)}:{i}" for i, (p, _, _) in enumerate(SNIPPETS)])
def test_python_snippet_prints_what_the_page_says(page, code, expected, fmu_path):
    assert expected is not None, f"{page.name}: a Python snippet without its output block:\n{code}"
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"snippet failed:\n{code}\n{done.stderr}"
    assert done.stdout == expected, f"{page.name}: the snippet printed\n{done.stdout}\nthe page says\n{expected}"


def test_shell_snippets_run_or_say_why_not(tmp_path):
    binary = ROOT / "target" / "release" / "lamfin"
    subprocess.run([cargo(), "build", "--release", "-q", "--bin", "lamfin"], cwd=ROOT, check=True)
    ran = 0
    for page in PAGES:
        for skipped, lang, code, _ in blocks(page):
            if lang != "sh" or skipped:
                continue
            for line in code.splitlines():
                command = line.split("#")[0].strip()
                if not command:
                    continue
                assert command.startswith(LAMFIN), f"{page.name}: unmarked shell line that the test cannot run: {line!r}"
                done = subprocess.run(str(binary) + command[len(LAMFIN):], shell=True, cwd=tmp_path,
                                      capture_output=True, text=True, timeout=300)
                assert done.returncode == 0, f"{page.name}: {command}\n{done.stderr}"
                ran += 1
    assert ran >= 4


def tracked_files():
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    return [ROOT / name for name in listed.decode().split("\0") if name]


LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_relative_links_resolve_inside_the_repository():
    checked = 0
    for path in tracked_files():
        if path.suffix not in (".md", ".html"):
            continue
        for target in LINK.findall(path.read_text()):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            file = target.split("#")[0]
            assert not file.startswith("../"), f"{path.relative_to(ROOT)}: link {target} climbs out of its folder"
            resolved = (path.parent / file).resolve()
            assert resolved.is_relative_to(ROOT), f"{path.relative_to(ROOT)}: link {target} leaves the repository"
            assert resolved.exists(), f"{path.relative_to(ROOT)}: link {target} points at nothing"
            if "#" in target and resolved.suffix == ".md":
                anchor = target.split("#", 1)[1]
                assert anchor in anchors(resolved), f"{path.relative_to(ROOT)}: link {target}: no such heading"
            checked += 1
    assert checked >= 8


def anchors(page):
    """GitHub's anchors of a page's headings: lower case, punctuation dropped, spaces to '-'."""
    headings = re.findall(r"^#+ (.*)$", BLOCK.sub("", page.read_text()), re.M)
    return {re.sub(r"[^\w\- ]", "", h.lower().replace("`", "")).replace(" ", "-") for h in headings}


def test_nothing_points_outside_the_repository():
    # Built from pieces, so that this file does not match itself.
    outside = re.compile("|".join([r"\.\./" + "shared", "shared/" + "MODEL", "MODEL" + r"\.md", "STYLE" + r"\.md"]))
    offenders = []
    for path in tracked_files():
        try:
            text = path.read_text()
        except (UnicodeDecodeError, IsADirectoryError):
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if outside.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not offenders, "references outside the repository:\n" + "\n".join(offenders)
