"""The results table: one CSV row per case, appended as cases finish (so an interrupted
sweep keeps what it finished), rewritten in case order at the end. Floats are written with
repr, which reads back to the same double: two runs of the same sweep give the same bytes.
A column that has a unit carries it in its heading, in brackets: `mean_thrust [N]`."""

import csv
import io
import os
from pathlib import Path

from .cosim import FIGURES


def columns(param_names, figures=FIGURES):
    return ["case", "key", *param_names, "status", *figures, "message"]


def heading(column, unit):
    """A column's heading: its name, and its unit in brackets if it has one."""
    return f"{column} [{unit}]" if unit else column


def _text(value):
    return repr(value) if isinstance(value, float) else str(value)


def _value(column, text):
    if column == "case":
        return int(text)
    if column in ("key", "status", "message"):
        return text
    return float(text)


class Table:
    """The CSV at `path` with `columns`, each headed by heading(column, units.get(column));
    rows are dicts keyed by column."""

    def __init__(self, path, columns, units=None):
        self.path = Path(path)
        self.columns = columns
        self.header = [heading(c, (units or {}).get(c, "")) for c in columns]

    def read(self):
        """(rows, discarded): the complete rows of a file with this header; a file with another
        header (another sweep) or a cut last line counts as discarded."""
        if not self.path.exists():
            return [], 0
        text = self.path.read_text()
        cut = 0 if text.endswith("\n") else 1  # a row cut short by an interruption
        lines = list(csv.reader(io.StringIO(text[: text.rfind("\n") + 1])))
        if not lines:
            return [], 0
        if lines[0] != self.header:
            return [], len(lines) - 1
        rows, discarded = [], cut
        for line in lines[1:]:
            try:
                if len(line) != len(self.header):
                    raise ValueError
                rows.append({c: _value(c, t) for c, t in zip(self.columns, line)})
            except ValueError:
                discarded += 1
        return rows, discarded

    def write(self, rows):
        """Replace the file with `rows`, atomically."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".tmp")
        with tmp.open("w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(self.header)
            for row in rows:
                w.writerow([_text(row[c]) for c in self.columns])
        os.replace(tmp, self.path)

    def append(self, row):
        with self.path.open("a", newline="") as f:
            csv.writer(f, lineterminator="\n").writerow([_text(row[c]) for c in self.columns])
            f.flush()
            os.fsync(f.fileno())


def write_parquet(path, table, rows):
    """The rows of `table` as Parquet, under the CSV's headings (needs pyarrow)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = {h: [row[c] for row in rows] for c, h in zip(table.columns, table.header)}
    pq.write_table(pa.table(data), path)

