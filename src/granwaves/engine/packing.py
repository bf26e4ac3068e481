"""Initial placement: shrunken grains on a lattice, free of overlaps by construction.

The grains start with diameters s0 d_i (s0 < 1) on the sites of a rectangular lattice
whose spacing exceeds s0 * diameter_max, at random sites and with a random shift along x
that keeps them apart; run.py then grows them back to d_i while the walls shear.
This is O(N) and needs no rejection sampling, whatever the target phi.
"""

from __future__ import annotations

import math

import numpy as np

from granwaves.config import ConfigError, RunConfig
from granwaves.engine.state import State

#: Gap left between the largest shrunken grains on neighbouring sites (fraction of spacing).
LATTICE_CLEARANCE = 0.02


def place_on_lattice(cfg: RunConfig, state: State, rng: np.random.Generator) -> float:
    """Put the free grains of `state` on lattice sites; return the shrink factor s0.

    The state's radii are set to s0 d_i / 2 and the velocities to the nominal shear profile
    u_x = shear_rate (z - H / 2) (H: the period L_z of a Lees-Edwards cell).
    """
    g = state.grains
    n = state.n_free
    length = state.length
    gap = cfg.gap_height
    d = g.diameter
    d_max = float(d.max())
    # the Lees-Edwards cell is periodic in z: its lattice's rows keep one spacing across
    # the boundary as between themselves
    wall_r = 0.0 if cfg.lees_edwards else 0.5 * cfg.wall_grain_diameter
    # Largest s0 whose lattice (spacing s0 d_max (1 + clearance)) holds the n grains between
    # the wall rows, and s0 <= 1.
    s0 = 1.0
    while True:
        spacing = s0 * d_max * (1.0 + LATTICE_CLEARANCE)
        z_lo = wall_r + 0.5 * s0 * d_max * (1.0 + LATTICE_CLEARANCE)
        z_hi = gap - z_lo
        n_x = int(length / spacing)
        n_z = int((z_hi - z_lo) / spacing) + 1 if z_hi > z_lo else 0
        if n_x * n_z >= n:
            break
        s0 *= 0.98
        if s0 < 0.2:
            raise ConfigError([f"n_grains: {n} grains do not fit between the walls of a cell "
                               f"{length:.4g} d long and {gap:.4g} d high; allowed: fewer "
                               "grains or a lower phi"])
    sites = rng.permutation(n_x * n_z)[:n]
    ix, iz = np.divmod(sites, n_z)
    step_x = length / n_x
    step_z = (z_hi - z_lo) / (n_z - 1) if n_z > 1 else 0.0
    # A shift along x of up to half of the free room on each side keeps neighbours apart.
    room = np.maximum(step_x - s0 * d, 0.0)
    shift = (rng.random(n) - 0.5) * 0.9 * room
    g.pos[:n, 0] = ((ix + 0.5) * step_x + shift) % length
    g.pos[:n, 1] = z_lo + iz * step_z if n_z > 1 else 0.5 * gap
    g.rad[:n] = 0.5 * s0 * d
    g.vel[:, 0] = cfg.shear_rate * (g.pos[:n, 1] - 0.5 * gap)
    g.vel[:, 1] = 0.0
    g.spin[:] = 0.0
    return s0


def estimated_length(cfg: RunConfig, diameters: np.ndarray, wall_depletion: float) -> float:
    """First guess of the cell length L giving bulk phi = cfg.phi [d].

    The free grains' area is spread over the gap minus a depleted depth `wall_depletion`
    (in wall-grain diameters) next to each wall line; run.py corrects L by feedback.
    """
    area = float(np.sum(math.pi * diameters**2 / 4.0))
    usable = cfg.gap_height - 2.0 * wall_depletion * cfg.wall_grain_diameter
    return area / (cfg.phi * usable)
