"""The cases of a sweep: a full grid or a Latin hypercube over named parameters, plus fixed
settings; each case keyed by a hash of everything that determines its result."""

import hashlib
import itertools
import json
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Case:
    index: int
    key: str
    params: dict


@dataclass(frozen=True)
class Range:
    low: float
    high: float
    log: bool = False


def grid(axes):
    """Every combination of `axes` ({name: [values]}), the first axis varying slowest."""
    names = list(axes)
    return [dict(zip(names, values)) for values in itertools.product(*axes.values())]


def latin_hypercube(ranges, n, seed):
    """n points over `ranges` ({name: Range}): each range cut in n equal strata (in log10 for
    a log range), every stratum used once per parameter, the pairing shuffled by `seed`."""
    rng = np.random.default_rng(seed)
    points = [{} for _ in range(n)]
    for name, r in ranges.items():
        u = (rng.permutation(n) + rng.random(n)) / n
        lo, hi = (math.log10(r.low), math.log10(r.high)) if r.log else (r.low, r.high)
        values = lo + u * (hi - lo)
        for p, v in zip(points, values):
            p[name] = float(10.0**v) if r.log else float(v)
    return points


def case_key(params, t_end, step, fmu_sha256):
    """What determines a case's row: its parameters, the horizon, the step and the FMU."""
    text = json.dumps({"params": params, "t_end": t_end, "step": step, "fmu": fmu_sha256}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def cases(points, fixed, t_end, step, fmu_sha256):
    """The sweep's cases: every point with the fixed settings added (a point's own value wins)."""
    out = []
    for i, point in enumerate(points):
        params = {**fixed, **point}
        out.append(Case(i, case_key(params, t_end, step, fmu_sha256), params))
    return out
