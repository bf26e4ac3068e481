"""The state of a run: the records the step loop works on (records.py), plus its progress.

A checkpoint is exactly these records + `meta` (checkpoint.py), so a resumed run continues
bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from granwaves.binary_collision import damping_ratio
from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.engine.contacts import N_STATS
from granwaves.engine.integrate import N_SERIES
from granwaves.engine.records import Counters, Grains, Pairs, Params, Record, Tones
from granwaves.engine.ticks import N_PARTS
from granwaves.measure.sample import N_GS, N_PROF

#: Version of what the state's records mean, stored in checkpoints (checkpoint.py). Bump it
#: when a record's fields or their meaning change. 5: the Lees-Edwards cell
#: (Pairs.ghost_of, Counters.n_ghost, Params.lees_edwards, Record.u_hat_cos and
#: density_hat); 4: Record.ticks, the loop's profile;
#: 3: named records (Grains, Pairs, Tones, Record, Params, Counters) instead of one dict of
#: arrays with index arrays for the parameters and counters (2); 2: a flat pair list
#: instead of fixed slots per grain (1).
STATE_LAYOUT = 5

#: Initial capacity of the pair list per free grain (doubled automatically when a rebuild
#: needs more; the paper cell lists 2-3 pairs per grain in the half list).
INITIAL_PAIRS_PER_GRAIN = 8

#: The records of a State that hold arrays, by attribute name (checkpoint.py stores them).
ARRAY_RECORDS = {"grains": Grains, "pairs": Pairs, "tones": Tones, "record": Record}
#: The records of scalars.
SCALAR_RECORDS = {"params": Params, "counters": Counters}


@dataclass
class State:
    """The records of one run (shapes in `new_state`); meta: JSON-able progress of the
    phases (run.py)."""

    grains: Grains
    pairs: Pairs
    tones: Tones
    record: Record
    params: Params
    counters: Counters
    meta: dict = field(default_factory=dict)

    @property
    def n_free(self) -> int:
        return self.params.n_free

    @property
    def length(self) -> float:
        return self.params.length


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
    """The records of a run of cfg with the given free-grain diameters [N] and cell length L.

    Positions and velocities are zero (packing.py places the grains); the wall rows have
    their grains touching, centres on z = 0 (bottom) and z = H (top), the top row shifted
    by half a spacing (a Lees-Edwards cell has none). n_samples: length of the record;
    n_sample_steps: steps per sample.
    """
    n = diameters.size
    h_gap = cfg.gap_height
    n_wall, spacing = (0, 0.0) if cfg.lees_edwards else wall_layout(length,
                                                                    cfg.wall_grain_diameter)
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
    params = Params(
        dt=float(cfg.time_step), kn=float(cfg.kn), kt=float(cfg.kt),
        friction=float(cfg.friction), length=float(length), gap=float(h_gap),
        half_wall_speed=float(0.5 * cfg.wall_velocity), skin=float(cfg.neighbour_skin),
        max_overlap=float(cfg.max_overlap),
        ke_scale=float(0.5 * mass.sum() * (0.5 * cfg.wall_velocity) ** 2),
        damping_scale=float(2.0 * damping_ratio(cfg.restitution) * math.sqrt(cfg.kn)),
        n_free=n, lees_edwards=cfg.lees_edwards, n_wall_bottom=n_wall,
        n_sample=int(n_sample_steps), recording=False,
        record_start=0)
    counters = Counters(step=0, sample=0, rebuild=True, n_rebuilds=0, shift_bottom=0.0,
                        shift_top=0.0, t_build=0.0, ke_prev=0.0, phi_sum=0.0, phi_samples=0,
                        n_ghost=0)
    n_bins = max(1, int(round(h_gap / cfg.profile_bin_width)))
    tones = cfg.forcing
    capacity = n * INITIAL_PAIRS_PER_GRAIN
    # the cos and density projections exist in the Lees-Edwards cell only
    n_periodic_modes, n_periodic_samples = ((cfg.n_modes, n_samples) if cfg.lees_edwards
                                            else (0, 0))
    grains = Grains(
        pos=pos, vel=np.zeros((n, 2)), spin=np.zeros(n), rad=rad, diameter=diameters.copy(),
        mass=mass, inv_mass=1.0 / mass, inertia=inertia, inv_inertia=1.0 / inertia,
        wall_base=wall_base, force=np.zeros((n, 2)), torque=np.zeros(n),
        vel_pred=np.zeros((n, 2)), pos_build=np.zeros((n, 2)), sin_kz=np.zeros(n),
        cos_kz=np.zeros(n))
    # int32 ids and float32 damping keep the streamed pairs small (20 bytes each)
    pairs = Pairs(pair_i=np.zeros(capacity, np.int32), nbr=np.zeros(capacity, np.int32),
                  nbr_start=np.zeros(n + 1, np.int64), hist=np.zeros(capacity),
                  gam=np.zeros(capacity, np.float32), ghost_of=np.zeros(n, np.int64))
    forcing = Tones(
        direction=np.array([TONE_DIRECTIONS.index(t.direction) for t in tones], np.int64),
        amplitude=np.array([t.amplitude for t in tones], float),
        angular_frequency=np.array([t.angular_frequency for t in tones], float))
    record = Record(wall_force=np.zeros(4), stats=np.zeros(N_STATS), gs=np.zeros(N_GS),
                    series=np.zeros((N_SERIES, n_samples)),
                    u_hat=np.zeros((2, cfg.n_modes, n_samples)),
                    u_hat_cos=np.zeros((2, n_periodic_modes, n_periodic_samples)),
                    density_hat=np.zeros((2, n_periodic_modes, n_periodic_samples)),
                    prof=np.zeros((N_PROF, n_bins)),
                    ticks=np.zeros(N_PARTS, np.int64))
    return State(grains=grains, pairs=pairs, tones=forcing, record=record, params=params,
                 counters=counters)


def grow_pairs(state: State) -> None:
    """Double the capacity of the pair list, keeping every listed pair and its history."""
    bigger = {}
    for name in ("pair_i", "nbr", "hist", "gam"):
        old = getattr(state.pairs, name)
        bigger[name] = np.zeros(2 * old.size, old.dtype)
        bigger[name][:old.size] = old
    state.pairs = state.pairs._replace(**bigger)


def rescale_length(state: State, factor: float) -> None:
    """Affine change of the cell length L -> factor L: free-grain x, wall-grain spacing and
    wall shifts scale together (z, velocities and contact history are unchanged); the
    neighbour list is rebuilt at the next step."""
    n = state.n_free
    g = state.grains
    length = state.params.length * factor
    state.params = state.params._replace(length=length)
    g.pos[:n, 0] *= factor
    g.pos[:n, 0] %= length
    g.wall_base[:] *= factor
    c = state.counters
    state.counters = c._replace(shift_bottom=c.shift_bottom * factor,
                                shift_top=c.shift_top * factor, rebuild=True)
