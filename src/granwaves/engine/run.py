"""`simulate(cfg) -> xarray.Dataset`: one DEM run of the paper's Couette cell.

    from granwaves.config import RunConfig
    from granwaves.engine.run import simulate
    ds = simulate(RunConfig.from_dict({"phi": 0.78, "kn": 1e5}))

Preparation (docs/engine.md, "Preparation and the bulk volume fraction"): grains placed
shrunken on a lattice (packing.py) and grown back to their diameters while the walls shear;
then a sheared transient during which the cell length L is corrected so that the *bulk* phi
(central half of the gap, exact disk-slab areas) reaches cfg.phi, L frozen for the rest of
the transient, then the record. A record whose bulk phi misses cfg.phi by more than
cfg.phi_tolerance is reported loudly (log warning and the `phi_target_missed` attribute).
"""

from __future__ import annotations

import logging
import math
import sys
import time
from typing import TextIO

import numpy as np
import xarray as xr

from granwaves.config import RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.checkpoint import load_checkpoint, save_checkpoint
from granwaves.engine.ordering import sort_grains
from granwaves.engine.output import build_dataset
from granwaves.engine.packing import estimated_length, place_on_lattice
from granwaves.engine.restart import state_from_run_file
from granwaves.engine.schedule import (
    FEEDBACK_MAX_CHANGE,
    GROWTH_INCREMENTS,
    Schedule,
    make_schedule,
)
from granwaves.engine.state import State, draw_diameters, new_state, rescale_length

log = logging.getLogger("granwaves.engine")

#: Growth increments between two spatial sorts during the preparation.
GROWTH_SORT_EVERY = 50

#: Depleted depth next to each wall line, in wall-grain diameters, for the first guess of L:
#: WALL_DEPLETION at phi >= 0.78, growing by WALL_DEPLETION_SLOPE per unit of phi below,
#: calibrated on the final L of sheared paper cells (H = 40 d). A good first guess matters
#: beyond speed: the bulk phi answers an affine change of L at once and then partly relaxes
#: back over several strains, so a feedback that has to move L far ends biased
#: (docs/engine.md, "Preparation and the bulk volume fraction").
WALL_DEPLETION = 0.76
WALL_DEPLETION_SLOPE = 8.0


def simulate(cfg: RunConfig, *, checkpoint: str | None = None,
             progress: TextIO | None = sys.stderr, progress_every: float = 10.0) -> xr.Dataset:
    """Run cfg from packing to the end of the record; return the run Dataset.

    checkpoint: path of the checkpoint file; if it holds a checkpoint of the same resolved
    config the run resumes from it (bit-identical to an uninterrupted run), and it is
    rewritten every cfg.checkpoint_every_strain. progress: stream for progress lines (None:
    silent), at most one every progress_every seconds of wall time.
    Raises ConfigError before any stepping for bad settings, BlowUpError on a blow-up.
    """
    cfg.validate()
    sched = make_schedule(cfg)
    config_json = cfg.to_json()
    state = load_checkpoint(checkpoint, config_json) if checkpoint else None
    if state is None:
        state = initial_state(cfg, sched)
    else:
        log.info("resuming from %s at step %d", checkpoint, state.counters.step)
    reporter = _Progress(progress, progress_every, sched, cfg.n_grains)
    t_c = cfg.contact_duration
    while state.meta["phase"] != "done":
        _run_phase(cfg, sched, state, t_c, reporter, checkpoint, config_json)
    return build_dataset(cfg, state, sched)


#: The smallest run that goes through every kernel of a real run (growth, sorts, rebuilds,
#: sampling; the forcing is an argument of the same step loop, not a kernel of its own).
TINY_RUN = dict(n_grains=100, gap_height=10.0, kn=1e4, growth_strain=1.0,
                transient_strain=0.0, record_strain=0.02, samples_per_strain=100,
                checkpoint_every_strain=0)


def compile_kernels() -> float:
    """Run TINY_RUN once, so that numba compiles the engine's kernels into its on-disk cache
    (or loads them from it); return the seconds it took. The run's own warnings (it misses
    its phi target by design) are not shown."""
    start = time.perf_counter()
    was_disabled, log.disabled = log.disabled, True
    try:
        simulate(RunConfig.from_dict(TINY_RUN), progress=None)
    finally:
        log.disabled = was_disabled
    return time.perf_counter() - start


def initial_state(cfg: RunConfig, sched: Schedule) -> State:
    """Diameters drawn from cfg.seed, cell length (cfg.cell_length or the first guess of
    the feedback), grains on a lattice; or, with cfg.start_from, the final state of that run
    file at the start of the transient (engine/restart.py)."""
    if cfg.start_from is not None:
        return state_from_run_file(cfg, sched, _sort_cell(cfg))
    rng = np.random.default_rng(cfg.seed)
    diameters = draw_diameters(cfg, rng)
    if cfg.cell_length is not None:
        length = cfg.cell_length
    elif cfg.lees_edwards:  # the global phi is the bulk phi: exactly cfg.phi
        length = float(np.sum(np.pi * diameters**2 / 4.0)) / (cfg.phi * cfg.gap_height)
    else:
        depletion = WALL_DEPLETION + WALL_DEPLETION_SLOPE * max(0.0, 0.78 - cfg.phi)
        length = estimated_length(cfg, diameters, depletion)
    state = new_state(cfg, diameters, length, sched.n_samples, sched.n_sample)
    s0 = place_on_lattice(cfg, state, rng)
    sort_grains(state, _sort_cell(cfg))
    # No bulk forcing while the grains grow: the loose, still-overlapping packing is not the
    # flow being probed, and a strong multi-tone forcing blew it up. It starts with the
    # transient (end of _run_phase's growth), so the record sees a steady forced state.
    state.tones.amplitude[:] = 0.0
    state.meta = {"phase": "grow", "phase_step": 0, "s0": s0, "feedback": [],
                  "initial_length": length, "rng_state": rng.bit_generator.state}
    return state


def prepared_state(cfg: RunConfig, until: str = "record") -> tuple[State, Schedule]:
    """A new state of cfg advanced, silently and without checkpoints, to the start of
    phase `until` ("transient": after the growth; "record": after the transient)."""
    order = ("grow", "transient", "record", "done")
    if until not in order:
        raise ValueError(f"until={until!r}; allowed: one of {list(order)}")
    sched = make_schedule(cfg)
    state = initial_state(cfg, sched)
    reporter = _Progress(None, 0.0, sched, cfg.n_grains)
    while order.index(state.meta["phase"]) < order.index(until):
        _run_phase(cfg, sched, state, cfg.contact_duration, reporter, None, "")
    return state, sched


def _run_phase(cfg, sched, state, t_c, reporter, checkpoint, config_json) -> None:
    meta = state.meta
    n = state.n_free
    phase = meta["phase"]
    if phase == "grow":
        for k in range(meta["phase_step"] // sched.growth_chunk, GROWTH_INCREMENTS):
            s = meta["s0"] + (1.0 - meta["s0"]) * (k + 1) / GROWTH_INCREMENTS
            g = state.grains
            g.rad[:n] = 0.5 * g.diameter * (1.0 if k == GROWTH_INCREMENTS - 1 else s)
            state.counters = state.counters._replace(rebuild=True)
            if k % GROWTH_SORT_EVERY == 0:
                sort_grains(state, _sort_cell(cfg))
            advance(state, sched.growth_chunk, cfg.shear_rate, t_c)
            meta["phase_step"] += sched.growth_chunk
            reporter.update(state, "grow")
        meta.update(phase="transient", phase_step=0)
        state.counters = state.counters._replace(phi_sum=0.0, phi_samples=0)
        state.tones.amplitude[:] = [tone.amplitude for tone in cfg.forcing]
        return
    length = sched.transient_steps if phase == "transient" else sched.record_steps
    while meta["phase_step"] < length:
        done = meta["phase_step"]
        stop = min(length, done + sched.chunk_steps)
        feedback = phase == "transient" and done < sched.feedback_end
        if feedback:
            stop = min(stop, (done // sched.window_steps + 1) * sched.window_steps)
        step = state.counters.step
        for every in (sched.sort_steps, sched.checkpoint_steps if checkpoint else 0):
            if every:  # stop on the next multiple of `every` (absolute step)
                stop = min(stop, done + (step // every + 1) * every - step)
        advance(state, stop - done, cfg.shear_rate, t_c)
        meta["phase_step"] = stop
        if state.counters.step % sched.sort_steps == 0:
            sort_grains(state, _sort_cell(cfg))
        if feedback and stop % sched.window_steps == 0:
            if stop > sched.feedback_start:
                _correct_length(cfg, sched, state)
            else:  # still developing: forget this window
                state.counters = state.counters._replace(phi_sum=0.0, phi_samples=0)
        reporter.update(state, phase)
        if (sched.checkpoint_steps and checkpoint
                and state.counters.step % sched.checkpoint_steps == 0):
            save_checkpoint(state, config_json, checkpoint)
    if phase == "transient":
        meta.update(phase="record", phase_step=0)
        state.params = state.params._replace(recording=True,
                                             record_start=state.counters.step)
        state.counters = state.counters._replace(sample=0)
        state.record.wall_force[:] = 0.0
    else:
        meta["phase"] = "done"
        reporter.finish(state)


def _sort_cell(cfg: RunConfig) -> float:
    """Band and cell width of the spatial sort: a neighbour-list cell of free grains [d]."""
    return cfg.diameter_max + cfg.neighbour_skin


def _correct_length(cfg: RunConfig, sched: Schedule, state: State) -> None:
    """Set L from the bulk phi measured over the windows so far.

    At fixed structure the bulk phi is inversely proportional to L, so window k, measured
    at L_k, estimates the length that gives the target: L*_k = L_k phi_k / phi_target.
    One window's phi is noisy and correlated over strains (docs/engine.md), so L is set to
    the mean of L*_k over the latest half of the windows: the error shrinks as
    1/sqrt(windows) while the older windows, taken while the flow was still settling, drop
    out. Capped at FEEDBACK_MAX_CHANGE per window.
    """
    phi = state.counters.phi_sum / state.counters.phi_samples
    state.counters = state.counters._replace(phi_sum=0.0, phi_samples=0)
    history = state.meta["feedback"]
    strain = state.counters.step / sched.steps_per_strain
    history.append([round(strain, 6), phi, state.length, state.length * phi / cfg.phi])
    estimates = [h[3] for h in history[len(history) // 2:]]
    factor = float(np.mean(estimates)) / state.length
    factor = min(max(factor, 1.0 - FEEDBACK_MAX_CHANGE), 1.0 + FEEDBACK_MAX_CHANGE)
    rescale_length(state, factor)
    log.debug("strain %.3f: bulk phi %.5f -> L = %.5f", strain, phi, state.length)


class _Progress:
    """Progress lines: phase, strain done, steps/s, ns per particle-step in wall time and in
    the process's CPU time (the two part when other jobs share the cores), time left."""

    def __init__(self, stream, every, sched: Schedule, n_grains: int):
        self.stream, self.every, self.sched, self.n = stream, every, sched, n_grains
        self.t0 = self.t_last = time.perf_counter()
        self.cpu0 = time.process_time()
        self.step0 = None

    def update(self, state: State, phase: str) -> None:
        now = time.perf_counter()
        step = state.counters.step
        if self.step0 is None:
            self.step0 = step
            self.t0 = now
            self.cpu0 = time.process_time()
            return
        if self.stream is None or now - self.t_last < self.every:
            return
        self.t_last = now
        rate = (step - self.step0) / max(now - self.t0, 1e-9)
        cpu_ns = 1e9 * (time.process_time() - self.cpu0) / max((step - self.step0) * self.n, 1)
        total = self.sched.total_steps
        left = (total - step) / rate if rate > 0 else math.inf
        spsn = self.sched.steps_per_strain
        print(f"granwaves simulate: {phase}, strain {step / spsn:.2f} of {total / spsn:.2f} "
              f"({100 * step / total:.1f} %), {rate:.0f} steps/s "
              f"({1e9 / (rate * self.n):.1f} ns/particle-step, {cpu_ns:.1f} CPU), "
              f"time left {_hms(left)}", file=self.stream, flush=True)

    def finish(self, state: State) -> None:
        if self.stream is not None:
            print(f"granwaves simulate: done, {state.counters.step} steps in "
                  f"{_hms(time.perf_counter() - self.t0)}", file=self.stream, flush=True)


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    s = int(seconds)
    return f"{s // 3600}h{s % 3600 // 60:02d}m{s % 60:02d}s" if s >= 3600 else \
        f"{s // 60}m{s % 60:02d}s"
