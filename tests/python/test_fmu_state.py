"""FMU state through fmpy: get/set and serialize/de-serialize roll a Co-Simulation and a
Model Exchange instance back to the exact same trajectory."""

from ctypes import POINTER, c_double

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave


def test_co_simulation_state_rolls_back_bit_for_bit(fmu_path, fmu_dir):
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out = [vr[n] for n in ["theta", "omega", "tau_p", "I_F", "q[17]", "f_contact[17]"]]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin", instanceName="state")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()

    def run(k0, n):
        rows = []
        for k in range(k0, k0 + n):
            fmu.setReal([vr["tau_A"]], [0.02 if k < 150 else -0.03])
            fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            rows.append(fmu.getReal(out))
        return np.array(rows)

    run(0, 100)
    state = fmu.getFMUstate()
    first = run(100, 150)
    fmu.setFMUstate(state)
    assert np.array_equal(run(100, 150), first)
    blob = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    other = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(other)
    assert np.array_equal(run(100, 150), first)
    fmu.freeFMUstate(other)
    fmu.terminate()
    fmu.freeInstance()


def test_model_exchange_state_restores_states_and_derivatives(fmu_path, fmu_dir):
    md = read_model_description(fmu_path)
    fmu = FMU2Model(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="LaminatedFin", instanceName="me-state")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    vr_tau = next(v.valueReference for v in md.modelVariables if v.name == "tau_A")
    fmu.setReal([vr_tau], [0.02])
    nx = len(md.derivatives)
    x = np.zeros(nx)
    dx = np.zeros(nx)
    px, pdx = x.ctypes.data_as(POINTER(c_double)), dx.ctypes.data_as(POINTER(c_double))
    fmu.getContinuousStates(px, nx)
    for _ in range(50):
        fmu.getDerivatives(pdx, nx)
        x += 1e-3 * dx
        fmu.setContinuousStates(px, nx)
    blob = fmu.serializeFMUstate(fmu.getFMUstate())
    saved_x = x.copy()
    fmu.getDerivatives(pdx, nx)
    saved_dx = dx.copy()
    x += 0.01
    fmu.setContinuousStates(px, nx)
    fmu.setFMUstate(fmu.deSerializeFMUstate(blob))
    fmu.getContinuousStates(px, nx)
    fmu.getDerivatives(pdx, nx)
    assert np.array_equal(x, saved_x)
    assert np.array_equal(dx, saved_dx)
    fmu.freeInstance()
