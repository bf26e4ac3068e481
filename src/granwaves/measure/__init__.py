"""Grain measurements taken inside the engine's step loop (docs/model.md, "Measurements"):
mode projections, bulk phi, the kinetic part of the bulk stress, profiles, kinetic energy;
exact disk-slab areas. Numba functions on the engine's arrays; the step loop
(engine/integrate.py) calls them on sampling steps. The wall stresses and the contact
virial come from the contacts (engine/contacts.py, engine/integrate.py)."""
