"""Parameter sweeps of the laminated fin FMU under the chapter's PD servo (fmpy
Co-Simulation), run serially, on a local Dask cluster or on an existing one.

Kept free of imports: a Dask scheduler that receives this package (shipping.py)
imports it without needing fmpy.
"""
