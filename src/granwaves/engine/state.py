"""The state of a run: every array the step loop touches, plus the run's progress.

All arrays live in one dict so that a checkpoint is exactly `arrays` + `meta` (checkpoint.py)
and a resumed run continues bit for bit. Index layout: free grains 0..N-1, then the bottom
wall grains, then the top wall grains (pos and rad have N + N_wall rows, the rest N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.engine.contact_law import damping_ratio
from granwaves.engine.contacts import N_STATS
from granwaves.engine.integrate import (
    FP_DAMPING_SCALE,
    FP_DT,
    FP_GAP,
    FP_HALF_WALL_SPEED,
    FP_KE_SCALE,
    FP_KN,
    FP_KT,
    FP_LENGTH,
    FP_MAX_OVERLAP,
    FP_MU,
    FP_SKIN,
    IP_N_FREE,
    IP_N_SAMPLE,
    IP_N_WALL_BOTTOM,
    IS_REBUILD,
    N_FPAR,
    N_FST,
    N_IPAR,
    N_IST,
    N_SERIES,
)
from granwaves.measure.sample import N_GS, N_PROF

#: Version of what the state arrays mean, stored in checkpoints (checkpoint.py). Bump it when
#: an array's meaning changes. 2: a flat pair list (pair_i, nbr, hist, gam, row offsets
#: nbr_start) instead of fixed slots per grain (1).
STATE_LAYOUT = 2

#: Initial capacity of the pair list per free grain (doubled automatically when a rebuild
#: needs more; the paper cell lists 2-3 pairs per grain in the half list).
INITIAL_PAIRS_PER_GRAIN = 8


@dataclass
class State:
    """arrays: name -> ndarray (shapes in `new_state`); meta: JSON-able progress scalars."""

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def n_free(self) -> int:
        return int(self.arrays["ipar"][IP_N_FREE])

    @property
    def length(self) -> float:
        return float(self.arrays["fpar"][FP_LENGTH])


def draw_diameters(cfg: RunConfig, rng: np.random.Generator) -> np.ndarray:
    """Free-grain diameters [N] from cfg.diameter_distribution ("uniform" in d, or
    "uniform_area": uniform in d^2) between diameter_min and diameter_max [d]."""
    a, b = cfg.diameter_min, cfg.diameter_max
    u = rng.random(cfg.n_grains)
    if cfg.diameter_distribution == "uniform":
        return a + (b - a) * u
    return np.sqrt(a * a + (b * b - a * a) * u)


def wall_layout(length: float, wall_diameter: float) -> tuple[int, float]:
    """(grains per wall, spacing): touching grains, spacing L / n as close to the wall-grain
    diameter as an integer number of grains allows."""
    n = max(3, int(round(length / wall_diameter)))
    return n, length / n


def new_state(cfg: RunConfig, diameters: np.ndarray, length: float, n_samples: int,
              n_sample_steps: int) -> State:
    """Arrays for a run of cfg with the given free-grain diameters [N] and cell length L.

    Positions and velocities are zero (packing.py places the grains); the wall rows have
    their grains touching, centres on z = 0 (bottom) and z = H (top), the top row shifted
    by half a spacing. n_samples: length of the record; n_sample_steps: steps per sample.
    """
    n = diameters.size
    h_gap = cfg.gap_height
    n_wall, spacing = wall_layout(length, cfg.wall_grain_diameter)
    n_tot = n + 2 * n_wall
    mass = math.pi * diameters**2 / 4.0  # rho = 1 (2D density)
    inertia = mass * diameters**2 / 8.0  # disk: m d^2 / 8
    rad = np.empty(n_tot)
    rad[:n] = 0.5 * diameters
    rad[n:] = 0.5 * cfg.wall_grain_diameter
    pos = np.zeros((n_tot, 2))
    pos[n + n_wall:, 1] = h_gap
    wall_base = np.concatenate([np.arange(n_wall) * spacing,
                                (np.arange(n_wall) + 0.5) * spacing])
    fpar = np.zeros(N_FPAR)
    fpar[FP_DT] = cfg.time_step
    fpar[FP_KN] = cfg.kn
    fpar[FP_KT] = cfg.kt
    fpar[FP_MU] = cfg.friction
    fpar[FP_LENGTH] = length
    fpar[FP_GAP] = h_gap
    fpar[FP_HALF_WALL_SPEED] = 0.5 * cfg.wall_velocity
    fpar[FP_SKIN] = cfg.neighbour_skin
    fpar[FP_MAX_OVERLAP] = cfg.max_overlap
    fpar[FP_KE_SCALE] = 0.5 * mass.sum() * (0.5 * cfg.wall_velocity) ** 2
    fpar[FP_DAMPING_SCALE] = 2.0 * damping_ratio(cfg.restitution) * math.sqrt(cfg.kn)
    ipar = np.zeros(N_IPAR, np.int64)
    ipar[IP_N_FREE] = n
    ipar[IP_N_WALL_BOTTOM] = n_wall
    ipar[IP_N_SAMPLE] = n_sample_steps
    ist = np.zeros(N_IST, np.int64)
    ist[IS_REBUILD] = 1
    n_bins = max(1, int(round(h_gap / cfg.profile_bin_width)))
    tones = cfg.forcing
    arrays = dict(
        pos=pos, vel=np.zeros((n, 2)), spin=np.zeros(n), rad=rad, diameter=diameters.copy(),
        mass=mass, inv_mass=1.0 / mass, inertia=inertia, inv_inertia=1.0 / inertia,
        wall_base=wall_base,
        # the pair list (neighbours.py): int32 ids and float32 damping keep the streamed
        # pairs small (20 bytes each)
        pair_i=np.zeros(n * INITIAL_PAIRS_PER_GRAIN, np.int32),
        nbr=np.zeros(n * INITIAL_PAIRS_PER_GRAIN, np.int32), nbr_start=np.zeros(n + 1, np.int64),
        hist=np.zeros(n * INITIAL_PAIRS_PER_GRAIN),
        gam=np.zeros(n * INITIAL_PAIRS_PER_GRAIN, np.float32),
        pos_build=np.zeros((n, 2)), force=np.zeros((n, 2)), torque=np.zeros(n),
        vel_pred=np.zeros((n, 2)), sin_kz=np.zeros(n), cos_kz=np.zeros(n),
        fpar=fpar, ipar=ipar, fst=np.zeros(N_FST), ist=ist,
        tone_dir=np.array([TONE_DIRECTIONS.index(t.direction) for t in tones], np.int64),
        tone_amp=np.array([t.amplitude for t in tones], float),
        tone_omega=np.array([t.angular_frequency for t in tones], float),
        wall_force=np.zeros(4), stats=np.zeros(N_STATS), gs=np.zeros(N_GS),
        series=np.zeros((N_SERIES, n_samples)), u_hat=np.zeros((2, cfg.n_modes, n_samples)),
        prof=np.zeros((N_PROF, n_bins)),
        info=np.zeros(4, np.int64), finfo=np.zeros(1),
    )
    return State(arrays=arrays)


def grow_pairs(state: State) -> None:
    """Double the capacity of the pair list, keeping every listed pair and its history."""
    a = state.arrays
    for name in ("pair_i", "nbr", "hist", "gam"):
        bigger = np.zeros(2 * a[name].size, a[name].dtype)
        bigger[:a[name].size] = a[name]
        a[name] = bigger


def rescale_length(state: State, factor: float) -> None:
    """Affine change of the cell length L -> factor L: free-grain x, wall-grain spacing and
    wall shifts scale together (z, velocities and contact history are unchanged); the
    neighbour list is rebuilt at the next step."""
    from granwaves.engine.integrate import FS_SHIFT_BOTTOM, FS_SHIFT_TOP

    a = state.arrays
    n = state.n_free
    a["fpar"][FP_LENGTH] *= factor
    a["pos"][:n, 0] *= factor
    a["pos"][:n, 0] %= a["fpar"][FP_LENGTH]
    a["wall_base"] *= factor
    a["fst"][FS_SHIFT_BOTTOM] *= factor
    a["fst"][FS_SHIFT_TOP] *= factor
    a["ist"][IS_REBUILD] = 1
