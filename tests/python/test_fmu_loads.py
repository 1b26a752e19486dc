"""The forces on the body through fmpy: the water's force on the film, the pivot and the two
base-joint reactions exist as outputs, move with the fin, and sum to the water's force (the
contact forces and the closure reaction are internal)."""

import numpy as np
from fmpy import simulate_fmu

LOADS = ["F_hydro_x", "F_hydro_y", "F_pivot_x", "F_pivot_y",
         "F_base_R_x", "F_base_R_y", "F_base_L_x", "F_base_L_y"]


def test_loads_sum_to_the_water_force(fmu_path):
    t = np.array([0.0, 0.3, 0.3001, 0.6])
    signal = np.array([(0.0, 0.04), (0.3, 0.04), (0.3001, -0.04), (0.6, -0.04)],
                      dtype=[("time", np.float64), ("tau_A", np.float64)])
    res = simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=float(t[-1]),
                       output_interval=1e-3, input=signal, output=LOADS)
    for axis in "xy":
        total = res[f"F_pivot_{axis}"] + res[f"F_base_R_{axis}"] + res[f"F_base_L_{axis}"]
        assert np.max(np.abs(total - res[f"F_hydro_{axis}"])) < 1e-12
    # The fin pushes the film: the pivot and the bases carry load, and the water resists.
    assert np.max(np.abs(res["F_pivot_x"])) > 0.05
    assert np.max(np.abs(res["F_base_R_x"])) > 0.01 and np.max(np.abs(res["F_base_L_x"])) > 0.01
    assert np.max(np.abs(res["F_hydro_x"])) > 1e-4
