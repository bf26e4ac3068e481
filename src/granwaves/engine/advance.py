"""Advance a State by n steps: the one Python entry to the numba step loop.

Grows the pair list's capacity when a rebuild needs more (the loop stops before the step
starts, so the retry is exact), and turns the loop's blow-up codes into a BlowUpError that
names the step, the strain, the grains and the likely cause (docs/engine.md, "Reliability").
"""

from __future__ import annotations

import signal

from granwaves.engine.contacts import ESCAPED, KE_JUMP, NOT_FINITE, OK, OVERFLOW, OVERLAP_BLOWUP
from granwaves.engine.integrate import KE_JUMP_FACTOR, run_chunk
from granwaves.engine.records import Fault
from granwaves.engine.state import State, grow_pairs

#: Signals held while the numba loop runs. A Python handler that raises while numba boxes the
#: loop's returned records (a stop request from the terminal or the scheduler) crashes the
#: process with SIGSEGV; held, the signal is delivered as soon as the chunk has returned,
#: where raising is safe (chunks last well under a second).
HELD_SIGNALS = {signal.SIGINT, signal.SIGTERM}


class BlowUpError(RuntimeError):
    """The simulation became unphysical (NaN, huge overlap, kinetic-energy jump)."""


def advance(state: State, n_steps: int, shear_rate: float, t_c: float) -> None:
    """Run n_steps steps in place; raise BlowUpError on a blow-up.

    shear_rate and t_c (contact duration of the lightest pair) only word the diagnostic.
    """
    target = state.counters.step + n_steps
    while state.counters.step < target:
        held = signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)
        try:
            status, state.counters, fault = run_chunk(
                target - state.counters.step, state.grains, state.pairs, state.tones,
                state.record, state.params, state.counters)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
        if status == OK:
            continue
        if status == OVERFLOW:
            grow_pairs(state)
            continue
        raise BlowUpError(_diagnostic(state, status, fault, shear_rate, t_c))


def _diagnostic(state: State, status: int, fault: Fault, shear_rate: float,
                t_c: float) -> str:
    dt = state.params.dt
    step = fault.step
    where = f"step {step} (time {step * dt:.6g}, strain {step * dt * shear_rate:.4g})"
    cause = (f"likely cause: dt = {dt:.4g} too large for kn (contact duration of the "
             f"lightest pair t_c = {t_c:.4g}, dt / t_c = {dt / t_c:.3g}) or a forcing far "
             "beyond the linear regime")
    value = fault.value
    if status == OVERLAP_BLOWUP:
        what = (f"overlap {value:.3g} of the smaller diameter between grains {fault.grain} "
                f"and {fault.other} exceeds max_overlap = {state.params.max_overlap:.3g}")
    elif status == NOT_FINITE:
        what = f"kinetic energy is {value!r} (not finite); first bad grain {fault.grain}"
    elif status == KE_JUMP:
        what = (f"kinetic energy jumped to {value:.4g}, more than {KE_JUMP_FACTOR:g} x the "
                f"previous sample and the wall-speed scale; fastest grain {fault.grain}")
    elif status == ESCAPED:
        what = f"grain {fault.grain} left the gap or has a non-finite position"
    else:
        what = f"unknown status {status}"
    return f"simulation blew up at {where}: {what}; {cause}"
