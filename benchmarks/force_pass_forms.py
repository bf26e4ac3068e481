"""The force pass in the forms it could take, on one state: what each costs, and whether it
sums the same forces as the engine's.

    .venv/bin/python benchmarks/force_pass_forms.py [--grains 2000 8000] [--reps 200]

At the study's numerics (config/config.yaml's run_defaults: kn 1e5, dt_fraction 0.08, skin
0.3 d) each case prepares a sheared wall cell (benchmarks/engine.py) and times these forms
of one force pass on its listed pairs, on process CPU time, the forms alternating, best of
5 bursts of `--reps` passes each:

- engine: engine/contacts.py contact_forces, one pass over the listed pairs with one
  branch, the contact test;
- branch-free: the contact law evaluated on every listed pair, its results selected by the
  test and stored per pair, then scattered in list order (as a SIMD kernel would have it);
- select, contacts, scatter: a branch-free selection of the touching pairs (one index
  stored per listed pair, the count moving on a hit), the contact law over that compact
  list (iterations independent of one another, no branch), then the forces scattered in
  list order;
- select, gather, SIMD contacts, scatter: the same selection, the contact law's inputs
  gathered into contiguous rows, the contact law over the rows (compiled without the
  division-by-zero checks, which is what lets LLVM vectorise it: 4 pairs per AVX2
  instruction, IEEE arithmetic, no fastmath), then the scatter; each of its four stages is
  also timed alone;
- distance test alone: the branch-free test over the listed pairs, counting the hits and
  nothing else: what any form that reads the whole list pays before any force;
- engine with fastmath: the engine's kernel compiled with fastmath (reassociation, FMA) and
  without the division-by-zero checks: not the engine's numbers (the largest relative
  difference of a force is printed);
- touching first (a bound): the engine's kernel on the list reordered with the pairs
  touching now first, what a list sorted so at each rebuild gives at the rebuild itself (its
  contacts then change until the next one): not the same order of the force sums;
- touching only (a bound): the engine's kernel on the touching pairs alone, a perfect list.

The three rewritten forms sum the same contacts in the same order: their forces, torques,
wall forces and histories are compared with the engine's bit for bit (printed). A
microbenchmark that repeats one pass on a frozen state reads the branchy forms low (the
branch predictor learns the repeated sequence; BENCHMARKS.md): the comparisons with the
branch-free forms are in their favour, not against them.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from engine import study_state
from numba import njit

from granwaves.engine.contacts import (
    OK,
    OVERLAP_BLOWUP,
    WF_BOTTOM_X,
    WF_BOTTOM_Z,
    WF_TOP_X,
    WF_TOP_Z,
    contact_forces,
    spring_dashpot,
)
from granwaves.engine.packed import AFX, AFZ, ATQ, KR, KVPX, KVPZ, KVX, KVZ, KW, KX, KZ, packed_copy


@njit(inline="always", cache=True)
def _separation(kin, i, j, length):
    """(dx, dz, r_i + r_j) of pair (i, j), the minimum image as selects (no branch)."""
    half = 0.5 * length
    dx = kin[j, KX] - kin[i, KX]
    wrapped = dx - length if dx > half else dx
    wrapped = wrapped + length if dx < -half else wrapped
    return wrapped, kin[j, KZ] - kin[i, KZ], kin[i, KR] + kin[j, KR]


@njit(inline="always", cache=True)
def _contact_law(kin, i, j, dx, dz, xi, gam_p, kn, kt, mu, dt):
    """(f_x, f_z, F_t, xi after the step, overlap) of a pair at separation (dx, dz): the
    engine's expressions in the engine's order (engine/contacts.py)."""
    ri = kin[i, KR]
    rj = kin[j, KR]
    r = math.sqrt(dx * dx + dz * dz)
    nx = dx / r
    nz = dz / r
    delta = ri + rj - r
    rot = ri * kin[i, KW] + rj * kin[j, KW]
    vn = (kin[i, KVPX] - kin[j, KVPX]) * nx + (kin[i, KVPZ] - kin[j, KVPZ]) * nz
    vrx = kin[i, KVX] - kin[j, KVX] - rot * nz
    vrz = kin[i, KVZ] - kin[j, KVZ] + rot * nx
    vt = vrz * nx - vrx * nz
    fn, ft, xi = spring_dashpot(delta, vn, vt, xi, gam_p, kn, kt, mu, dt)
    return -fn * nx - ft * nz, -fn * nz + ft * nx, ft, xi, delta


@njit(cache=True)
def _scatter(kin, acc, pair_i, nbr, listed, n, pf, n_free, n_wall_bottom_end, wall_force):
    """acc, wall_force += the forces pf[c] of pairs listed[c], c < n, in that order."""
    for c in range(n):
        p = listed[c]
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        fx = pf[c, 0]
        fz = pf[c, 1]
        ft = pf[c, 2]
        acc[i, AFX] += fx
        acc[i, AFZ] += fz
        acc[i, ATQ] += kin[i, KR] * ft
        if j < n_free:
            acc[j, AFX] -= fx
            acc[j, AFZ] -= fz
            acc[j, ATQ] += kin[j, KR] * ft
        elif j < n_wall_bottom_end:
            wall_force[WF_BOTTOM_X] -= fx
            wall_force[WF_BOTTOM_Z] -= fz
        else:
            wall_force[WF_TOP_X] -= fx
            wall_force[WF_TOP_Z] -= fz


@njit(cache=True)
def branch_free(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free, n_wall_bottom_end, length,
                dt, kn, kt, mu, max_overlap, wall_force, listed, pf):
    """The contact law on every listed pair, selected by the contact test; then the scatter."""
    status = OK
    for p in range(n_pairs):
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        dx, dz, rs = _separation(kin, i, j, length)
        touch = dx * dx + dz * dz < rs * rs
        fx, fz, ft, xi, delta = _contact_law(kin, i, j, dx, dz, hist[p], gam[p], kn, kt, mu,
                                             dt)
        hist[p] = xi if touch else 0.0
        pf[p, 0] = fx if touch else 0.0
        pf[p, 1] = fz if touch else 0.0
        pf[p, 2] = ft if touch else 0.0
        listed[p] = p
        blown = touch and delta > 2.0 * max_overlap * min(kin[i, KR], kin[j, KR])
        status = OVERLAP_BLOWUP if blown else status
    _scatter(kin, acc, pair_i, nbr, listed, n_pairs, pf, n_free, n_wall_bottom_end, wall_force)
    return status


@njit(cache=True)
def select_contacts_scatter(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                            n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap, wall_force,
                            listed, pf):
    """Branch-free selection of the touching pairs, the contact law on them, the scatter."""
    n = 0
    for p in range(n_pairs):
        dx, dz, rs = _separation(kin, np.uint32(pair_i[p]), np.uint32(nbr[p]), length)
        listed[n] = p
        n += dx * dx + dz * dz < rs * rs
    start = 0  # the histories of the pairs between two touching ones go back to 0
    for c in range(n):
        hist[start:listed[c]] = 0.0
        start = listed[c] + 1
    hist[start:n_pairs] = 0.0
    status = OK
    for c in range(n):
        p = listed[c]
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        dx, dz, _ = _separation(kin, i, j, length)
        pf[c, 0], pf[c, 1], pf[c, 2], hist[p], delta = _contact_law(
            kin, i, j, dx, dz, hist[p], gam[p], kn, kt, mu, dt)
        blown = delta > 2.0 * max_overlap * min(kin[i, KR], kin[j, KR])
        status = OVERLAP_BLOWUP if blown else status
    _scatter(kin, acc, pair_i, nbr, listed, n, pf, n_free, n_wall_bottom_end, wall_force)
    return status


@njit(cache=True)
def _select(kin, pair_i, nbr, n_pairs, length, listed):
    """listed[:n] <- the touching pairs, in list order (branch-free); n."""
    n = 0
    for p in range(n_pairs):
        dx, dz, rs = _separation(kin, np.uint32(pair_i[p]), np.uint32(nbr[p]), length)
        listed[n] = p
        n += dx * dx + dz * dz < rs * rs
    return n


@njit(cache=True)
def _gather(kin, pair_i, nbr, listed, n, hist, gam, length, soa):
    """soa[:, :n] <- the contact law's inputs of the touching pairs, one row per quantity
    (dx, dz, r_i, r_j, spin_i, spin_j, predicted and half-step relative velocities, xi,
    gamma_n): contiguous, so that the contact law over them vectorises."""
    for c in range(n):
        p = listed[c]
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        soa[0, c], soa[1, c], _ = _separation(kin, i, j, length)
        soa[2, c] = kin[i, KR]
        soa[3, c] = kin[j, KR]
        soa[4, c] = kin[i, KW]
        soa[5, c] = kin[j, KW]
        soa[6, c] = kin[i, KVPX] - kin[j, KVPX]
        soa[7, c] = kin[i, KVPZ] - kin[j, KVPZ]
        soa[8, c] = kin[i, KVX] - kin[j, KVX]
        soa[9, c] = kin[i, KVZ] - kin[j, KVZ]
        soa[10, c] = hist[p]
        soa[11, c] = gam[p]


@njit(cache=True, error_model="numpy")
def _contact_law_soa(n, soa, kn, kt, mu, dt, fx, fz, ft, xi, delta):
    """The contact law on soa[:, :n] (the engine's expressions and order, IEEE arithmetic:
    no fastmath), into 1-D outputs; error_model numpy takes out the division-by-zero
    branches, which is what lets LLVM vectorise the loop (a touching pair has r > 0)."""
    for c in range(n):
        dx = soa[0, c]
        dz = soa[1, c]
        ri = soa[2, c]
        rj = soa[3, c]
        r = math.sqrt(dx * dx + dz * dz)
        nx = dx / r
        nz = dz / r
        d = ri + rj - r
        rot = ri * soa[4, c] + rj * soa[5, c]
        vn = soa[6, c] * nx + soa[7, c] * nz
        vrx = soa[8, c] - rot * nz
        vrz = soa[9, c] + rot * nx
        vt = vrz * nx - vrx * nz
        fn, f_t, xi[c] = spring_dashpot(d, vn, vt, soa[10, c], soa[11, c], kn, kt, mu, dt)
        fx[c] = -fn * nx - f_t * nz
        fz[c] = -fn * nz + f_t * nx
        ft[c] = f_t
        delta[c] = d


@njit(cache=True)
def select_gather_contacts_scatter(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                                   n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap,
                                   wall_force, listed, pf, soa, out):
    """Select the touching pairs, gather their inputs into rows, the contact law over the
    rows (vectorised), then the histories and the scatter in list order."""
    n = _select(kin, pair_i, nbr, n_pairs, length, listed)
    _gather(kin, pair_i, nbr, listed, n, hist, gam, length, soa)
    _contact_law_soa(n, soa, kn, kt, mu, dt, out[0], out[1], out[2], out[3], out[4])
    hist[:n_pairs] = 0.0
    status = OK
    for c in range(n):
        p = listed[c]
        hist[p] = out[3, c]
        pf[c, 0] = out[0, c]
        pf[c, 1] = out[1, c]
        pf[c, 2] = out[2, c]
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        if out[4, c] > 2.0 * max_overlap * min(kin[i, KR], kin[j, KR]):
            status = OVERLAP_BLOWUP
    _scatter(kin, acc, pair_i, nbr, listed, n, pf, n_free, n_wall_bottom_end, wall_force)
    return status


@njit(cache=True)
def distance_test(kin, pair_i, nbr, n_pairs, length):
    """The number of touching pairs among the listed ones (branch-free)."""
    n = 0
    for p in range(n_pairs):
        dx, dz, rs = _separation(kin, np.uint32(pair_i[p]), np.uint32(nbr[p]), length)
        n += dx * dx + dz * dz < rs * rs
    return n


#: The engine's kernel compiled with fastmath and without the division-by-zero checks: the
#: sums are reassociated and contracted (FMA), so not the engine's numbers.
contact_forces_fastmath = njit(fastmath=True, error_model="numpy")(contact_forces.py_func)


@njit(cache=True)
def _passes(form, reps, kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free, n_wall_bottom_end,
            length, dt, kn, kt, mu, max_overlap, wall_force, listed, pf, soa, out, fault_grains,
            fault_value, n_touching):
    """reps passes of one form (FORMS), acc zeroed before each as in the step loop; the
    stages of the vectorised form (5-8) each on the state's selection (listed[:n_touching],
    made by the caller)."""
    hits = 0
    n = n_touching
    for _ in range(reps):
        acc[:n_free] = 0.0
        if form == 0:
            contact_forces(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                           n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap, wall_force,
                           fault_grains, fault_value)
        elif form == 1:
            branch_free(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free, n_wall_bottom_end,
                        length, dt, kn, kt, mu, max_overlap, wall_force, listed, pf)
        elif form == 2:
            select_contacts_scatter(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                                    n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap,
                                    wall_force, listed, pf)
        elif form == 3:
            select_gather_contacts_scatter(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                                           n_wall_bottom_end, length, dt, kn, kt, mu,
                                           max_overlap, wall_force, listed, pf, soa, out)
        elif form == 4:
            hits += distance_test(kin, pair_i, nbr, n_pairs, length)
        elif form == 5:
            hits += _select(kin, pair_i, nbr, n_pairs, length, listed)
        elif form == 6:
            _gather(kin, pair_i, nbr, listed, n, hist, gam, length, soa)
        elif form == 7:
            _contact_law_soa(n, soa, kn, kt, mu, dt, out[0], out[1], out[2], out[3], out[4])
        else:
            _scatter(kin, acc, pair_i, nbr, listed, n, pf, n_free, n_wall_bottom_end,
                     wall_force)
    return hits


@njit
def _fastmath_passes(reps, kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                     n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap, wall_force,
                     listed, pf, soa, out, fault_grains, fault_value, n_touching):
    for _ in range(reps):
        acc[:n_free] = 0.0
        contact_forces_fastmath(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free,
                                n_wall_bottom_end, length, dt, kn, kt, mu, max_overlap,
                                wall_force, fault_grains, fault_value)
    return 0


FORMS = {"engine": 0, "branch-free": 1, "select, contacts, scatter": 2,
         "select, gather, SIMD contacts, scatter": 3, "  its select": 5, "  its gather": 6,
         "  its SIMD contact law": 7, "  its scatter": 8, "distance test alone": 4,
         "engine with fastmath": None, "touching first (bound)": 0,
         "touching only (bound)": 0}
#: The forms that sum the engine's contacts in the engine's order: checked bit for bit.
SAME_ORDER = ("branch-free", "select, contacts, scatter",
              "select, gather, SIMD contacts, scatter", "engine with fastmath")


def case(n_grains: int, reps: int) -> dict:
    _, state = study_state(n_grains)
    g, p, pr = state.grains, state.params, state.pairs
    n = p.n_free
    kin, acc0 = packed_copy(g, p, pr, state.counters)
    n_listed = int(pr.nbr_start[n])
    pair_i, nbr = pr.pair_i[:n_listed], pr.nbr[:n_listed]
    touching = np.empty(n_listed, np.int64)
    n_touching = _select(kin, pair_i, nbr, n_listed, p.length, touching)
    touching = touching[:n_touching]
    order = np.arange(n_listed)
    lists = {"touching first (bound)": np.concatenate([touching, np.setdiff1d(order, touching)]),
             "touching only (bound)": touching}

    def runner(name):
        sub = lists.get(name, order)
        args = (pair_i[sub].copy(), nbr[sub].copy(), len(sub))
        hist0, gam = pr.hist[sub].copy(), pr.gam[sub].copy()

        def call(k):
            acc, hist, wall_force = acc0.copy(), hist0.copy(), np.zeros(4)
            listed = np.zeros(n_listed, np.int64)
            listed[:n_touching] = touching  # the stages' selection
            rest = (kin, acc, *args, hist, gam, n, n + p.n_wall_bottom, p.length, p.dt, p.kn,
                    p.kt, p.friction, p.max_overlap, wall_force, listed,
                    np.zeros((n_listed, 3)), np.zeros((12, n_listed)),
                    np.zeros((5, n_listed)), np.full(2, -1, np.int64), np.zeros(1),
                    n_touching)
            if FORMS[name] is None:
                _fastmath_passes(k, *rest)
            else:
                _passes(FORMS[name], k, *rest)
            return acc[:n], hist, wall_force
        return call

    calls = {name: runner(name) for name in FORMS}
    reference = calls["engine"](1)
    same = {}
    for name in SAME_ORDER:
        result = calls[name](1)
        same[name] = max(float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))
                         for a, b in zip(result, reference, strict=True))
    ns = {name: np.inf for name in calls}
    for _ in range(3):  # alternate the forms
        for name, call in calls.items():
            for _ in range(5):
                c0 = time.process_time()
                call(reps)
                ns[name] = min(ns[name], 1e9 * (time.process_time() - c0) / (reps * n))
    return {"n": n, "listed": n_listed / n, "touching": n_touching / n, "ns": ns,
            "same": same}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, nargs="+", default=[2000, 8000])
    parser.add_argument("--reps", type=int, default=200)
    args = parser.parse_args()
    print("one force pass in each form (CPU ns per particle-step, best of 15 bursts; study "
          "numerics; forms that sum in the engine's order are checked bit for bit)")
    print(f"{'N':>6} {'form':<40} {'ns':>7} {'/ engine':>8}  forces against the engine's")
    for n in args.grains:
        r = case(n, args.reps)
        print(f"{r['n']:>6} ({r['listed']:.2f} listed pairs and {r['touching']:.2f} touching "
              "per grain)")
        for name, value in r["ns"].items():
            diff = r["same"].get(name)
            word = ("" if diff is None else "bit-identical" if diff == 0.0 else
                    f"differs (largest relative difference {diff:.1e})")
            print(f"{'':>6} {name:<40} {value:>7.2f} {value / r['ns']['engine']:>8.2f}  {word}")


if __name__ == "__main__":
    main()
