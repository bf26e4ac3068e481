"""The step schedule of a run: every phase length and event as a whole number of steps.

Everything that changes the trajectory from Python (radius growth, cell-length feedback,
the start of the record) happens at step counts fixed here from the config alone, so a
run cut into chunks differently, or killed and resumed, follows the same trajectory.

Phases: "grow" (grains grown from s0 d_i to d_i while the walls shear, cfg.growth_strain),
"transient" (sheared, with the cell length L fed back on the bulk phi during its first
FEEDBACK_FRACTION, then L frozen), "record" (sampled), then "done".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from granwaves.config import RunConfig

#: Number of radius increments of the growth (one neighbour rebuild each).
GROWTH_INCREMENTS = 200
#: Strain over which the bulk phi is averaged before each correction of L.
FEEDBACK_WINDOW_STRAIN = 1.0
#: Corrections start after max(FEEDBACK_START_STRAIN, FEEDBACK_START_FRACTION x transient)
#: of the transient: the young flow is looser and its bulk compacts at fixed L as the wall
#: layers form, and a correction made on it sends L away, to come back only slowly
#: (docs/engine.md, "Preparation and the bulk volume fraction").
FEEDBACK_START_STRAIN = 2.0
FEEDBACK_START_FRACTION = 0.5
#: Fraction of the transient during which L is fed back; the rest relaxes at fixed L.
FEEDBACK_FRACTION = 0.9
#: Largest relative change of L per correction (keeps wall grains nearly touching).
FEEDBACK_MAX_CHANGE = 0.02
#: Strain between two spatial sorts of the grains in memory (ordering.py).
SORT_EVERY_STRAIN = 1.0
#: Particle-steps per call of the numba loop (a fraction of a second): sets the progress
#: cadence only.
CHUNK_PARTICLE_STEPS = 2.0e7


@dataclass(frozen=True)
class Schedule:
    """Step counts of a run (all ints except steps_per_strain)."""

    steps_per_strain: float
    n_sample: int  # steps per sample
    growth_chunk: int  # steps per growth increment
    growth_steps: int
    transient_steps: int
    window_steps: int  # steps per L correction
    feedback_start: int  # first transient step (from the phase start) of a window
    feedback_end: int  # last transient step (from the phase start) with a correction
    n_samples: int
    record_steps: int
    checkpoint_steps: int  # 0: no checkpoints
    sort_steps: int  # steps between spatial sorts (transient and record)
    chunk_steps: int

    @property
    def record_start(self) -> int:
        return self.growth_steps + self.transient_steps

    @property
    def total_steps(self) -> int:
        return self.record_start + self.record_steps


def make_schedule(cfg: RunConfig) -> Schedule:
    dt = cfg.time_step
    sps = 1.0 / (cfg.shear_rate * dt)
    n_sample = max(1, int(round(sps / cfg.samples_per_strain)))
    growth_chunk = max(1, int(math.ceil(cfg.growth_strain * sps / GROWTH_INCREMENTS)))
    transient = int(round(cfg.transient_strain * sps / n_sample)) * n_sample
    window = max(1, int(round(FEEDBACK_WINDOW_STRAIN * sps / n_sample))) * n_sample
    # a fixed cell_length, or a Lees-Edwards cell (its phi is imposed): no feedback
    feedback_end = (0 if cfg.cell_length is not None or cfg.lees_edwards
                    else int(FEEDBACK_FRACTION * transient // window) * window)
    start_strain = max(FEEDBACK_START_STRAIN, FEEDBACK_START_FRACTION * cfg.transient_strain)
    feedback_start = min(feedback_end, int(round(start_strain * sps / window)) * window)
    n_samples = max(1, int(round(cfg.record_strain * cfg.samples_per_strain)))
    checkpoint = int(round(cfg.checkpoint_every_strain * sps))
    chunk = max(n_sample, int(CHUNK_PARTICLE_STEPS / cfg.n_grains))
    return Schedule(steps_per_strain=sps, n_sample=n_sample, growth_chunk=growth_chunk,
                    # a run started from another's final state does not grow its grains
                    growth_steps=(0 if cfg.start_from is not None
                                  else growth_chunk * GROWTH_INCREMENTS),
                    transient_steps=transient,
                    window_steps=window, feedback_start=feedback_start,
                    feedback_end=feedback_end, n_samples=n_samples,
                    record_steps=n_samples * n_sample, checkpoint_steps=checkpoint,
                    sort_steps=max(1, int(round(SORT_EVERY_STRAIN * sps))),
                    chunk_steps=chunk)
