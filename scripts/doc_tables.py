#!/usr/bin/env python3
"""Renders the interface and parameter tables of docs/fmu.md from the committed
modelDescription.xml of each FMU (themselves rendered from the variable tables of
src/fmi2/models), between the page's `<!-- interface-table -->` and `<!-- parameter-table -->`
markers (the fin's), `<!-- servo-interface-table -->` ... (Servo.fmu's) and
`<!-- hull-interface-table -->` ... (Hull.fmu's).

    python3 scripts/doc_tables.py          # rewrite the tables in docs/fmu.md
    python3 scripts/doc_tables.py --check  # exit 1 if docs/fmu.md is stale

Arrays in the structured naming (`f_contact[1]` .. `f_contact[41]`) are one row each. Uses only
the standard library, so it runs before any venv exists.
"""

import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "fmu.md"
# (marker prefix, committed modelDescription.xml of the FMU)
SOURCES = (
    ("", ROOT / "modelDescription" / "modelDescription.xml"),
    ("servo-", ROOT / "modelDescription" / "Servo.xml"),
    ("hull-", ROOT / "modelDescription" / "Hull.xml"),
)


def variables(xml):
    root = ET.parse(xml).getroot()
    display = {}
    for unit in root.iter("Unit"):
        for d in unit.iter("DisplayUnit"):
            display[d.get("name")] = unit.get("name")
    enums = {t.get("name"): [i.get("name") for i in t.iter("Item")] for t in root.iter("SimpleType")}
    out = []
    for v in root.iter("ScalarVariable"):
        kind = next(iter(v))
        start = kind.get("start")
        if kind.tag == "Enumeration" and start is not None:
            items = enums.get(kind.get("declaredType"), [])
            start = items[int(start) - 1] if 0 < int(start) <= len(items) else start
        out.append({
            "name": v.get("name"),
            "causality": v.get("causality", "local"),
            "variability": v.get("variability", "continuous"),
            "unit": kind.get("unit", ""),
            "display": kind.get("displayUnit", ""),
            "start": start,
            "min": kind.get("min", ""),
            "max": kind.get("max", ""),
            "description": v.get("description", ""),
            "type": kind.tag,
        })
    return out


def grouped(vars_):
    """Rows with `name[i]` runs collapsed into `name[1..n]` (descriptions of the first)."""
    rows, seen = [], {}
    for v in vars_:
        m = re.fullmatch(r"(.+)\[(\d+)\](\)?)", v["name"])
        if not m:
            rows.append(dict(v))
            continue
        base = (m.group(1), m.group(3))
        if base in seen:
            seen[base]["count"] += 1
            continue
        row = dict(v, base=base, count=1)
        row["description"] = re.sub(r"\b(R|L)\d+\b", "R1..R21, L1..L20", row["description"], count=1)
        seen[base] = row
        rows.append(row)
    for r in rows:
        if "base" in r:
            prefix, suffix = r["base"]
            r["name"] = f"{prefix}[1..{r['count']}]{suffix}"
    return rows


def esc(text):
    return (text or "").replace("|", "\\|")


def interface_table(vars_):
    lines = ["| name | causality | unit | description |", "|---|---|---|---|"]
    for r in grouped([v for v in vars_ if v["causality"] in ("input", "output")]):
        lines.append(f"| `{r['name']}` | {r['causality']} | {esc(r['unit']) or '1'} | {esc(r['description'])} |")
    states = grouped([v for v in vars_ if v["causality"] == "local"])
    if states:
        names = ", ".join(f"`{r['name']}`" for r in states)
        lines.append("")
        lines.append(f"Model Exchange states and derivatives (local): {names}.")
    return "\n".join(lines)


def digits(text, n=10):
    """A Real's start or bound to n significant digits (the modelDescription has it exactly)."""
    try:
        return f"{float(text):.{n}g}"
    except (TypeError, ValueError):
        return text or ""


def parameter_table(vars_):
    lines = ["| name | unit | default | min | max | variability | description |",
             "|---|---|---|---|---|---|---|"]
    for v in vars_:
        if v["causality"] != "parameter":
            continue
        unit = esc(v["unit"]) or "1"
        if v["display"]:
            unit += f" (display {esc(v['display'])})"
        cells = [f"`{v['name']}`", unit, digits(v["start"]), digits(v["min"]), digits(v["max"]),
                 v["variability"], esc(v["description"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def render(text):
    blocks = []
    for prefix, xml in SOURCES:
        vars_ = variables(xml)
        blocks += [(prefix + "interface-table", interface_table(vars_)),
                   (prefix + "parameter-table", parameter_table(vars_))]
    for marker, table in blocks:
        pattern = re.compile(rf"(<!-- {marker} -->\n)(?:.*?\n)?(<!-- /{marker} -->)", re.S)
        if not pattern.search(text):
            sys.exit(f"docs/fmu.md has no <!-- {marker} --> ... <!-- /{marker} --> block")
        text = pattern.sub(lambda m: m.group(1) + table + "\n" + m.group(2), text)
    return text


def main():
    text = PAGE.read_text()
    new = render(text)
    if "--check" in sys.argv[1:]:
        if new != text:
            sys.exit("docs/fmu.md's tables are stale: run python3 scripts/doc_tables.py")
        return
    PAGE.write_text(new)


if __name__ == "__main__":
    main()
