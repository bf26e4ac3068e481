"""Engine speed: ns per particle-step (single thread, after JIT warm-up, measurements on),
numba compile times (cold and from the cache), and the scaling with N (docs/engine.md,
"Acceptance targets"; BENCHMARKS.md).

    .venv/bin/python benchmarks/engine.py            # paper cell + N = 500 ... 32000
    .venv/bin/python benchmarks/engine.py --quick    # paper cell only

Each case prepares a sheared state (growth + a short transient), then times the recording
phase (samples_per_strain samples per strain: projections, stresses, profiles, health),
on process CPU time and wall time. The cell keeps H = 40 d and scales its length with N.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

PAPER = dict(n_grains=2000, gap_height=40.0, phi=0.78, restitution=0.5, kn=1.0e6)


def _prepared(n_grains: int, kn: float, prep_strain: float):
    from granwaves.config import RunConfig
    from granwaves.engine.run import prepared_state

    cfg = RunConfig.from_dict({**PAPER, "n_grains": n_grains, "kn": kn,
                               "growth_strain": prep_strain, "transient_strain": prep_strain,
                               "record_strain": 1000.0, "checkpoint_every_strain": 0.0})
    state, sched = prepared_state(cfg, "record")
    return cfg, sched, state


def time_case(n_grains: int, kn: float, particle_steps: float) -> dict:
    """ns per particle-step of the record phase (CPU and wall), after a warm-up chunk."""
    from granwaves.engine.advance import advance
    from granwaves.engine.integrate import IS_SAMPLE, SR_N_CONTACTS

    # a sheared state: 2 + 2 strain of preparation for N <= 2000, 1 + 1 above (cost)
    cfg, sched, state = _prepared(n_grains, kn, 2.0 if n_grains <= 2000 else 1.0)
    t_c = cfg.contact_duration
    advance(state, sched.n_sample, cfg.shear_rate, t_c)  # warm-up
    n_steps = max(sched.n_sample, int(particle_steps / n_grains))
    c0, w0 = time.process_time(), time.perf_counter()
    advance(state, n_steps, cfg.shear_rate, t_c)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    k = int(state.ist[IS_SAMPLE])
    contacts = float(np.mean(state.series[SR_N_CONTACTS][max(0, k - 5):k]))
    return {"n": n_grains, "steps": n_steps, "cpu_ns": 1e9 * cpu / (n_steps * n_grains),
            "wall_ns": 1e9 * wall / (n_steps * n_grains),
            "contacts_per_grain": contacts / n_grains,
            "capacity": state.nbr.size / n_grains,
            "pairs": state.nbr_start[n_grains] / n_grains,
            "length": state.length}


def compile_times() -> tuple[float, float]:
    """(cold, cached) seconds to import the engine and run one tiny simulation's first step,
    each in a fresh interpreter, with an empty and then a warm numba cache."""
    code = ("import time; t=time.perf_counter();"
            "from granwaves.config import RunConfig;"
            "from granwaves.engine.run import simulate;"
            "simulate(RunConfig.from_dict(dict(n_grains=100, gap_height=10.0, kn=1e4,"
            "growth_strain=1.0, transient_strain=0.0, record_strain=0.02,"
            "samples_per_strain=100, checkpoint_every_strain=0)), progress=None);"
            "print(time.perf_counter()-t)")
    cache = tempfile.mkdtemp(prefix="gw-numba-")
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    try:
        out = [float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
               for _ in range(2)]
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    return out[0], out[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="paper cell only")
    parser.add_argument("--sizes", type=int, nargs="+", metavar="N",
                        help="grain numbers to time (default 500 2000 8000 32000)")
    parser.add_argument("--no-compile", action="store_true",
                        help="skip the compile-time measurement")
    parser.add_argument("--particle-steps", type=float, default=2e8,
                        help="particle-steps timed per case (default 2e8)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"load average (1 min) at start: {load:.2f}" + ("  (> 1.5: machine busy, numbers "
                                                           "pessimistic)" if load > 1.5 else ""))
    if not args.no_compile:
        cold, cached = compile_times()
        print(f"compile + first tiny run: cold cache {cold:.1f} s, warm cache {cached:.1f} s")
    cases = [2000] if args.quick else args.sizes or [500, 2000, 8000, 32000]
    print(f"{'N':>6} {'steps':>8} {'cpu ns/p-step':>14} {'wall ns/p-step':>15} "
          f"{'contacts/grain':>15} {'pairs/grain':>12} {'capacity':>9} {'L [d]':>8}")
    rows = []
    for n in cases:
        r = time_case(n, PAPER["kn"], args.particle_steps)
        rows.append(r)
        print(f"{r['n']:>6} {r['steps']:>8} {r['cpu_ns']:>14.1f} {r['wall_ns']:>15.1f} "
              f"{r['contacts_per_grain']:>15.2f} {r['pairs']:>12.2f} {r['capacity']:>9.0f} "
              f"{r['length']:>8.1f}",
              flush=True)
    if len(rows) > 1:
        cpu = [r["cpu_ns"] for r in rows]
        print(f"max / min cpu ns per particle-step over N: {max(cpu) / min(cpu):.2f} "
              "(flat within 1.5 required)")
    print(f"load average (1 min) at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
