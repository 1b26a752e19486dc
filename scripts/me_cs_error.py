"""Each side's error in the Model Exchange vs Co-Simulation agreement test
(tests/python/test_fmu_me_cvode.py::test_model_exchange_and_dopri5_co_simulation_agree), each
run of the same 2 s against the tightest one that runs, Dormand-Prince at rtol 1e-10 (at
1e-11 its step falls under the 1e-10 s minimum: the rate solve's own tolerance is the
right-hand side's noise).

    venv/bin/python scripts/me_cs_error.py      (the FMU built: cargo run --release -p fmu-build)
"""

import os
import sys
import tempfile
import zipfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
import test_fmu_me_cvode as me_tests  # noqa: E402  (the test's own model, loops and torque)

FMU = os.path.join(ROOT, "target", "fmu", "LaminatedFin.fmu")
PERIOD, T_END, H_CS = 1e-3, 2.0, 1e-4
N = round(T_END / PERIOD)


def model_exchange(fmu_dir, rtol):
    md, fmu = me_tests.model(FMU, fmu_dir, f"me-{rtol:g}")
    theta_ref = md_ref(md, "theta")
    theta = np.empty(N + 1)

    def sample(k, t):
        theta[k] = fmu.getReal([theta_ref])[0]

    me_tests.start(fmu, {md_ref(md, "tau_A"): me_tests.smooth_torque(0.0)})
    me_tests.me_loop(fmu, md, N, PERIOD, rtol, continuous=me_tests.smooth_torque,
                     on_instant=sample)
    fmu.freeInstance()
    return theta, md


def md_ref(md, name):
    return next(v.valueReference for v in md.modelVariables if v.name == name)


def main():
    if not os.path.exists(FMU):
        sys.exit("no FMU: run `cargo run --release -p fmu-build` first")
    fmu_dir = tempfile.mkdtemp()
    with zipfile.ZipFile(FMU) as z:
        z.extractall(fmu_dir)
    runs = {}
    md = None
    for rtol in [1e-8, 1e-9, 1e-10, 1e-11]:
        runs[f"CVode rtol {rtol:g}"], md = model_exchange(fmu_dir, rtol)
    for rtol, atol in [(1e-9, 1e-12), (1e-10, 1e-13)]:
        runs[f"Dormand-Prince rtol {rtol:g}"] = me_tests.dopri5_theta(md, fmu_dir, rtol, atol, N,
                                                                      PERIOD, H_CS)
    ref = runs["Dormand-Prince rtol 1e-10"]
    print("| run | max abs(theta - Dormand-Prince at rtol 1e-10) [rad] |")
    print("|---|---|")
    for name, theta in runs.items():
        print(f"| {name} | {np.max(np.abs(theta - ref)):.3e} |")
    test = np.max(np.abs(runs["CVode rtol 1e-08"] - runs["Dormand-Prince rtol 1e-09"]))
    print(f"\nThe test's pair (CVode rtol 1e-8 vs Dormand-Prince rtol 1e-9): {test:.3e} rad")


if __name__ == "__main__":
    main()
