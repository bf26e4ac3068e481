"""Advance a State by n steps: the one Python entry to the numba step loop.

Grows the pair list's capacity when a rebuild needs more (the loop stops before the step
starts, so the retry is exact), and turns the loop's blow-up codes into a BlowUpError that
names the step, the strain, the grains and the likely cause (SPEC §7, issue 7).
"""

from __future__ import annotations

from granwaves.engine.contacts import ESCAPED, KE_JUMP, NOT_FINITE, OK, OVERFLOW, OVERLAP_BLOWUP
from granwaves.engine.integrate import (
    FP_DT,
    FP_MAX_OVERLAP,
    IS_STEP,
    KE_JUMP_FACTOR,
    run_chunk,
)
from granwaves.engine.state import State, grow_pairs

#: The arrays of run_chunk's signature, in order.
LOOP_ARRAYS = ("pos", "vel", "spin", "rad", "mass", "inv_mass", "inertia", "inv_inertia",
               "wall_base", "pair_i", "nbr", "nbr_start", "hist", "gam", "pos_build", "force",
               "torque", "vel_pred", "sin_kz", "cos_kz", "fpar", "ipar", "fst", "ist",
               "tone_dir", "tone_amp", "tone_omega", "wall_force", "stats", "gs", "series",
               "u_hat", "prof", "info", "finfo")


class BlowUpError(RuntimeError):
    """The simulation became unphysical (NaN, huge overlap, kinetic-energy jump)."""


def advance(state: State, n_steps: int, shear_rate: float, t_c: float) -> None:
    """Run n_steps steps in place; raise BlowUpError on a blow-up.

    shear_rate and t_c (contact duration of the lightest pair) only word the diagnostic.
    """
    a = state.arrays
    target = int(a["ist"][IS_STEP]) + n_steps
    while a["ist"][IS_STEP] < target:
        left = target - int(a["ist"][IS_STEP])
        status = run_chunk(left, *(a[name] for name in LOOP_ARRAYS))
        if status == OK:
            continue
        if status == OVERFLOW:
            grow_pairs(state)
            continue
        raise BlowUpError(_diagnostic(state, int(status), shear_rate, t_c))


def _diagnostic(state: State, status: int, shear_rate: float, t_c: float) -> str:
    a = state.arrays
    _, i, j, step = (int(v) for v in a["info"])
    dt = float(a["fpar"][FP_DT])
    where = f"step {step} (time {step * dt:.6g}, strain {step * dt * shear_rate:.4g})"
    cause = (f"likely cause: dt = {dt:.4g} too large for kn (contact duration of the "
             f"lightest pair t_c = {t_c:.4g}, dt / t_c = {dt / t_c:.3g}) or a forcing far "
             "beyond the linear regime")
    value = float(a["finfo"][0])
    if status == OVERLAP_BLOWUP:
        what = (f"overlap {value:.3g} of the smaller diameter between grains {i} and {j} "
                f"exceeds max_overlap = {a['fpar'][FP_MAX_OVERLAP]:.3g}")
    elif status == NOT_FINITE:
        what = f"kinetic energy is {value!r} (not finite); first bad grain {i}"
    elif status == KE_JUMP:
        what = (f"kinetic energy jumped to {value:.4g}, more than {KE_JUMP_FACTOR:g} x the "
                f"previous sample and the wall-speed scale; fastest grain {i}")
    elif status == ESCAPED:
        what = f"grain {i} left the gap or has a non-finite position"
    else:
        what = f"unknown status {status}"
    return f"simulation blew up at {where}: {what}; {cause}"
