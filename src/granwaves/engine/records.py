"""The records the step loop works on: named, typed tuples that numba takes as one argument.

numba types each NamedTuple class apart (fields by name and type), so the kernel is called
with seven records instead of a long list of arrays whose order nothing checks. Arrays are
changed in place by the kernels; the scalar records (Params, Counters, Fault) are immutable:
the Python side changes a parameter with `_replace`, and the kernel returns the Counters it
has advanced. Index layout of the grain arrays: free grains 0..N-1, then the bottom wall
grains, then the top wall grains (pos and rad have N + N_wall rows, the other per-grain
arrays N; a Lees-Edwards cell has no wall
grains). Code units: lengths in d, density rho = 1 (docs/engine.md, "Model").
"""

from typing import NamedTuple

import numpy as np


class Grains(NamedTuple):
    """Per-grain arrays (float64): free grains, then wall grains where the shape says so."""

    pos: np.ndarray  # [N + N_wall, 2] x in [0, L), z
    vel: np.ndarray  # [N, 2] v(t - dt/2) between steps
    spin: np.ndarray  # [N] rotation rate
    rad: np.ndarray  # [N + N_wall] radius (free grains: grown during the preparation)
    diameter: np.ndarray  # [N] final diameter of the free grains
    mass: np.ndarray  # [N] pi d^2 / 4
    inv_mass: np.ndarray  # [N]
    inertia: np.ndarray  # [N] m d^2 / 8
    inv_inertia: np.ndarray  # [N]
    wall_base: np.ndarray  # [N_wall] wall-grain x at zero wall shift
    force: np.ndarray  # [N, 2] F(t) of the last step
    torque: np.ndarray  # [N]
    vel_pred: np.ndarray  # [N, 2] v(t) predicted for the damping
    pos_build: np.ndarray  # [N, 2] positions at the last neighbour rebuild
    sin_kz: np.ndarray  # [N] sin(pi z / H), kept for the forcing
    cos_kz: np.ndarray  # [N] cos(pi z / H)


class Pairs(NamedTuple):
    """The flat pair list (neighbours.py): entries nbr_start[i] <= p < nbr_start[i + 1] are
    the pairs of free grain i; the first nbr_start[N] entries of each array are in use."""

    pair_i: np.ndarray  # [capacity] int32 free grain i
    nbr: np.ndarray  # [capacity] int32 neighbour id j (free j > i, or a wall grain)
    nbr_start: np.ndarray  # [N + 1] int64 row offsets
    hist: np.ndarray  # [capacity] float64 tangential displacement xi [d]
    gam: np.ndarray  # [capacity] float32 normal damping gamma_n of the pair
    ghost_of: np.ndarray  # [N] int64 Lees-Edwards cell: the free grain each ghost row
                          # copies (ids N + g, g < Counters.n_ghost, are its image above)


class Tones(NamedTuple):
    """The bulk forcing: tone q adds amplitude[q] sin(angular_frequency[q] t) sin(pi z / H)
    along x (direction 0) or z (1) on every free grain."""

    direction: np.ndarray  # [n_tones] int64
    amplitude: np.ndarray  # [n_tones] force per grain
    angular_frequency: np.ndarray  # [n_tones]


class Record(NamedTuple):
    """What the loop measures: the recorded series and the accumulators behind them (row and
    entry names: SR_* in integrate.py, ST_* and WF_* in contacts.py, GS_* and PR_* in
    measure/sample.py)."""

    wall_force: np.ndarray  # [4] force of the grains on the walls, summed over the interval
    stats: np.ndarray  # [N_STATS] contact figures of the current sample
    gs: np.ndarray  # [N_GS] grain figures of the current sample
    series: np.ndarray  # [N_SERIES, n_samples]
    u_hat: np.ndarray  # [2, n_modes, n_samples] mode projections of v_x, v_z (on sin)
    u_hat_cos: np.ndarray  # [2, n_modes, n_samples] Lees-Edwards cell: on cos ([2, 0, 0]
                           # in the wall cell)
    density_hat: np.ndarray  # [2, n_modes, n_samples] Lees-Edwards cell: the density's
                             # projections on sin and cos ([2, 0, 0] in the wall cell)
    prof: np.ndarray  # [N_PROF, n_bins] profile accumulators, summed over samples
    ticks: np.ndarray  # [N_PARTS] int64 cycle-counter ticks spent in each part of the step
                       # loop since the start (ticks.py: a profile, not physics)


class Params(NamedTuple):
    """What the kernel reads and never changes. The Python side changes length (the L
    feedback) and recording / record_start (the start of the record) between chunks."""

    dt: float  # time step
    kn: float  # normal stiffness
    kt: float  # tangential stiffness
    friction: float  # Coulomb coefficient mu_p
    length: float  # cell length L [d]
    gap: float  # H, distance of the wall lines [d] (Lees-Edwards cell: the period L_z)
    half_wall_speed: float  # V / 2 = gamma_dot H / 2 (Lees-Edwards: gamma_dot L_z / 2)
    skin: float  # Verlet skin [d]
    max_overlap: float  # blow-up threshold, fraction of the smaller diameter
    ke_scale: float  # kinetic energy of all free mass at V / 2 (blow-up test)
    damping_scale: float  # 2 zeta sqrt(kn): gamma_n = damping_scale sqrt(m*)
    n_free: int  # N
    lees_edwards: bool  # periodic in z with sliding images, no walls (else the wall cell)
    n_wall_bottom: int  # bottom wall grains (ids N .. N + n_wall_bottom - 1)
    n_sample: int  # steps per sample
    recording: bool  # samples go to the record (else: to the L feedback's phi sums)
    record_start: int  # step of the record's start


class Counters(NamedTuple):
    """The state the kernel advances, returned by each call."""

    step: int  # steps done since the start of the run
    sample: int  # samples recorded
    rebuild: bool  # rebuild the pair list at the next step
    n_rebuilds: int
    shift_bottom: float  # x shift of the bottom wall row, in [0, L)
    shift_top: float  # (Lees-Edwards: shift_top - shift_bottom is the image's offset)
    t_build: float  # time of the last rebuild
    ke_prev: float  # kinetic energy of the previous sample (0: none yet)
    phi_sum: float  # bulk phi summed over the samples since the last L correction
    phi_samples: int  # samples in phi_sum
    n_ghost: int  # Lees-Edwards cell: ghost rows of the pair list (Pairs.ghost_of)


class Fault(NamedTuple):
    """Where a chunk stopped before its end (status != OK): the grains involved (-1: none),
    the step, and the offending value (overlap / smaller diameter, or kinetic energy)."""

    grain: int
    other: int
    step: int
    value: float


def scalar_record(cls, values) -> NamedTuple:
    """cls (Params or Counters) from a mapping of its fields, each cast to its declared
    type (a checkpoint stores them as 0-d arrays; numba compiles once per set of types)."""
    return cls(**{name: cls.__annotations__[name](values[name]) for name in cls._fields})
