"""The short runs whose numbers tests/data/engine_reference.npz holds (written by the engine
of commit 34a62ec, before the packed step loop): `python tests/engine_reference.py OUT.npz`
writes them again with the engine on sys.path."""

from __future__ import annotations

import sys

import numpy as np

#: A spontaneous and a forced run of a small cell at the study's numerics, short enough
#: that round-off from another CPU has not grown past 1e-9 by its end.
BASE = dict(n_grains=300, gap_height=20.0, phi=0.78, kn=1e5, dt_fraction=0.08,
            neighbour_skin=0.3, growth_strain=0.5, transient_strain=0.2, record_strain=0.1,
            samples_per_strain=200, checkpoint_every_strain=0.0, n_modes=2)
FORCING = [{"direction": "z", "amplitude": 0.5, "angular_frequency": 4.0},
           {"direction": "x", "amplitude": 0.3, "angular_frequency": 7.0}]
RUNS = {"spontaneous": BASE, "forced": {**BASE, "forcing": FORCING}}
#: The run-file variables compared (the trajectory: stresses, projections, profiles).
VARIABLES = ("pressure_bottom", "pressure_top", "shear_stress_bottom", "shear_stress_top",
             "bulk_stress_xx", "bulk_stress_zz", "bulk_stress_xz", "kinetic_energy",
             "n_contacts", "phi_bulk_series", "u_hat_z", "u_hat_x", "phi_profile",
             "u_x_profile", "grain_x", "grain_z")


def reference_arrays() -> dict[str, np.ndarray]:
    """{run/variable: values} of RUNS, simulated with the engine on sys.path."""
    from granwaves.config import RunConfig
    from granwaves.engine.run import simulate

    out = {}
    for name, cfg in RUNS.items():
        ds = simulate(RunConfig.from_dict(cfg), progress=None)
        for var in VARIABLES:
            out[f"{name}/{var}"] = np.asarray(ds[var].values)
    return out


if __name__ == "__main__":
    np.savez(sys.argv[1], **reference_arrays())
