"""Measurements taken inside the engine's step loop (SPEC §3): mode projections, wall and
bulk stresses, profiles, health figures. Numba functions on the engine's arrays; the step
loop (engine/integrate.py) calls them on sampling steps."""
