"""How much a tighter pair list could save: the force pass on sub-lists of the engine's list.

    .venv/bin/python benchmarks/pair_list_margin.py [--grains 2000 8000] [--reps 200]

At the study's numerics (config/config.yaml's run_defaults: kn 1e5, dt_fraction 0.08, skin
0.3 d) each case prepares a sheared wall cell (benchmarks/engine.py), then times the
engine's force pass (engine/contacts.py contact_forces, the same kernel and arguments as
the step loop) on the listed pairs and on the order-preserving sub-lists of the pairs whose
gap is below a margin m (m = 0: the touching pairs only, a perfect list). A sub-list in the
list's order sums the same contacts in the same order, so a two-level list (the Verlet list
rebuilt as now, a "hot" list of its pairs within m re-selected whenever the displacements
since the selection reach m) would leave the run files bit-identical; what it can save is
the force pass's time on the full list less its time on the sub-list, less the selection
pass (timed here: one branch-free compaction of the listed pairs) spread over the steps
between selections. Those steps are estimated from the engine's own rebuild interval at
its skin, scaled by m / skin (the displacement bound grows about linearly over such
intervals): an estimate, printed as one. Timings alternate between the lists, best of 5
bursts of `--reps` passes each, on process CPU time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from engine import study_state
from numba import njit

from granwaves.engine.contacts import contact_forces, minimum_image
from granwaves.engine.packed import KR, KX, KZ, packed_copy

MARGINS = (0.0, 0.02, 0.05, 0.1)


@njit(cache=True)
def _select(kin, pair_i, nbr, n_pairs, length, margin, keep):
    """keep[:n] <- the indices of the listed pairs with gap < margin, in list order
    (branch-free: the index is written at every pair, the count moves on a hit); n."""
    n = 0
    for p in range(n_pairs):
        i = pair_i[p]
        j = nbr[p]
        dx = minimum_image(kin[j, KX] - kin[i, KX], length)
        dz = kin[j, KZ] - kin[i, KZ]
        reach = kin[i, KR] + kin[j, KR] + margin
        keep[n] = p
        n += dx * dx + dz * dz < reach * reach
    return n


@njit(cache=True)
def _force_passes(reps, kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free, n_wall_bottom_end,
                  length, dt, kn, kt, mu, max_overlap, wall_force, fault_grains, fault_value):
    for _ in range(reps):
        acc[:n_free] = 0.0
        contact_forces(kin=kin, acc=acc, pair_i=pair_i, nbr=nbr, n_pairs=n_pairs, hist=hist,
                       gam=gam, n_free=n_free, n_wall_bottom_end=n_wall_bottom_end,
                       length=length, dt=dt, kn=kn, kt=kt, mu=mu, max_overlap=max_overlap,
                       wall_force=wall_force, fault_grains=fault_grains,
                       fault_value=fault_value)


@njit(cache=True)
def _selections(reps, kin, pair_i, nbr, n_pairs, length, margin, keep):
    n = 0
    for _ in range(reps):
        n = _select(kin, pair_i, nbr, n_pairs, length, margin, keep)
    return n


def _best_ns(call, reps: int, n_grains: int) -> float:
    """Best of 5 bursts: CPU ns per grain of one call."""
    best = np.inf
    for _ in range(5):
        c0 = time.process_time()
        call(reps)
        best = min(best, (time.process_time() - c0) / reps)
    return 1e9 * best / n_grains


def case(n_grains: int, reps: int) -> dict:
    _, state = study_state(n_grains)
    g, p, pr = state.grains, state.params, state.pairs
    n = p.n_free
    kin, acc = packed_copy(g, p, pr, state.counters)
    n_listed = int(pr.nbr_start[n])
    steps_per_rebuild = state.counters.step / max(1, state.counters.n_rebuilds)
    scratch = (np.zeros(4), np.full(2, -1, np.int64), np.zeros(1))

    def passes(pair_i, nbr, hist, gam, n_pairs):
        def call(k):
            _force_passes(k, kin, acc, pair_i, nbr, n_pairs, hist, gam, n,
                          n + p.n_wall_bottom, p.length, p.dt, p.kn, p.kt, p.friction,
                          p.max_overlap, *scratch)
        call(1)  # compile or load
        return call

    keep = np.empty(n_listed, np.int64)
    lists = {"listed": passes(pr.pair_i, pr.nbr, pr.hist.copy(), pr.gam, n_listed)}
    counts = {"listed": n_listed}
    select_ns = {}
    for m in MARGINS:
        k = _selections(1, kin, pr.pair_i, pr.nbr, n_listed, p.length, m, keep)
        idx = keep[:k].copy()
        counts[m] = k
        lists[m] = passes(pr.pair_i[idx].copy(), pr.nbr[idx].copy(), pr.hist[idx].copy(),
                          pr.gam[idx].copy(), k)
        select_ns[m] = _best_ns(lambda r, m=m: _selections(r, kin, pr.pair_i, pr.nbr,
                                                           n_listed, p.length, m, keep),
                                reps, n)
    force_ns = {name: [] for name in lists}
    for _ in range(3):  # alternate the lists
        for name, call in lists.items():
            force_ns[name].append(_best_ns(call, reps, n))
    return {"n": n, "skin": p.skin, "steps_per_rebuild": steps_per_rebuild,
            "pairs": {k: v / n for k, v in counts.items()},
            "force_ns": {k: min(v) for k, v in force_ns.items()}, "select_ns": select_ns}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, nargs="+", default=[2000, 8000])
    parser.add_argument("--reps", type=int, default=200)
    args = parser.parse_args()
    print("force pass on the engine's list and on its sub-lists within a margin m "
          "(CPU ns per particle-step; study numerics)")
    print(f"{'N':>6} {'list':>8} {'pairs/grain':>11} {'forces':>7} {'select':>7} "
          f"{'steps/select (est.)':>19} {'net saving (est.)':>17}")
    for n in args.grains:
        r = case(n, args.reps)
        full = r["force_ns"]["listed"]
        print(f"{r['n']:>6} {'listed':>8} {r['pairs']['listed']:>11.2f} {full:>7.2f} "
              f"{'':>7} {r['steps_per_rebuild']:>19.0f} {'':>17}  (skin {r['skin']} d: "
              f"the engine's rebuild interval)")
        for m in MARGINS:
            every = r["steps_per_rebuild"] * m / r["skin"]
            net = full - r["force_ns"][m] - (r["select_ns"][m] / every if every > 0 else
                                            np.inf)
            print(f"{'':>6} {f'm {m:g}':>8} {r['pairs'][m]:>11.2f} {r['force_ns'][m]:>7.2f} "
                  f"{r['select_ns'][m]:>7.2f} {every:>19.1f} {net:>17.2f}")


if __name__ == "__main__":
    main()
