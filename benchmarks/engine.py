"""Engine speed: ns per particle-step (single thread, after JIT warm-up, measurements on),
numba compile times (cold and from the cache), the scaling with N, and what a real run pays.

    .venv/bin/python benchmarks/engine.py            # paper cell + N = 500 ... 32000
    .venv/bin/python benchmarks/engine.py --quick    # paper cell only
    .venv/bin/python benchmarks/engine.py --run      # a real run's mix (simulate), broken down

Record mode (default): each case prepares a sheared state (growth + a short transient), then
times the recording phase (samples_per_strain samples per strain: projections, stresses,
profiles, health), on process CPU time and wall time. The cell keeps H = 40 d and scales its
length with N.

Run mode (--run): one `simulate` of the cell, the path a `granwaves simulate` job takes
(packing, growth, the transient with the L feedback, the sampled record, checkpoints into a
temporary folder, progress lines, the run file), with the CPU time of each stage taken in
process (relative costs hold under load), the steps and neighbour rebuilds of each phase,
and the in-loop split of the step loop's time: rebuilds and sampling steps costed by timing
those kernels on the run's final state, the rest the plain steps. Then the peak resident
memory of the process.
"""

from __future__ import annotations

import argparse
import copy
import io
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

# The numerics of BENCHMARKS.md's engine figures (dt = t_c/50, skin 0.1 d), not the schema
# defaults (the study's 0.08 and 0.3 d), so that the figures stay comparable.
PAPER = dict(n_grains=2000, gap_height=40.0, phi=0.78, restitution=0.5, kn=1.0e6,
             dt_fraction=0.02, neighbour_skin=0.1)


def study_numerics() -> dict:
    """The run_defaults of config/config.yaml that set the cost of a step."""
    import yaml

    with open(os.path.join(os.path.dirname(__file__), "..", "config", "config.yaml")) as fh:
        defaults = yaml.safe_load(fh)["run_defaults"]
    keys = ("kn", "kt_ratio", "restitution", "friction", "dt_fraction", "shear_rate",
            "samples_per_strain", "neighbour_skin", "n_modes")
    return {k: defaults[k] for k in keys if k in defaults}


def _prepared(n_grains: int, kn: float, prep_strain: float, extra: dict):
    from granwaves.config import RunConfig
    from granwaves.engine.run import prepared_state

    cfg = RunConfig.from_dict({**PAPER, **extra, "n_grains": n_grains, "kn": kn,
                               "growth_strain": prep_strain, "transient_strain": prep_strain,
                               "record_strain": 1000.0, "checkpoint_every_strain": 0.0})
    state, sched = prepared_state(cfg, "record")
    return cfg, sched, state


def study_state(n_grains: int):
    """(cfg, state): a sheared wall cell at the study's numerics (study_numerics; 2 + 2 strain
    of preparation for N <= 2000, 1 + 1 above), advanced one sampling interval."""
    from granwaves.engine.advance import advance

    extra = study_numerics()
    cfg, sched, state = _prepared(n_grains, extra["kn"], 2.0 if n_grains <= 2000 else 1.0,
                                  extra)
    advance(state, sched.n_sample, cfg.shear_rate, cfg.contact_duration)
    return cfg, state


def time_case(n_grains: int, kn: float, particle_steps: float, extra: dict) -> dict:
    """ns per particle-step of the record phase (CPU and wall), after a warm-up chunk; the
    loop's own profile of that phase (Record.ticks, per part and particle-step) and the
    floor's ns per particle-step on the same state (engine_floor.py)."""
    from engine_floor import floor_ns

    from granwaves.engine.advance import advance
    from granwaves.engine.integrate import SR_N_CONTACTS

    # a sheared state: 2 + 2 strain of preparation for N <= 2000, 1 + 1 above (cost)
    cfg, sched, state = _prepared(n_grains, kn, 2.0 if n_grains <= 2000 else 1.0, extra)
    t_c = cfg.contact_duration
    advance(state, sched.n_sample, cfg.shear_rate, t_c)  # warm-up
    n_steps = max(sched.n_sample, int(particle_steps / n_grains))
    ticks0 = state.record.ticks.copy()
    rate = _tick_rate()
    c0, w0 = time.process_time(), time.perf_counter()
    advance(state, n_steps, cfg.shear_rate, t_c)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    parts = 1e9 * (state.record.ticks - ticks0) / rate / (n_steps * n_grains)
    k = state.counters.sample
    contacts = float(np.mean(state.record.series[SR_N_CONTACTS][max(0, k - 5):k]))
    return {"n": n_grains, "steps": n_steps, "cpu_ns": 1e9 * cpu / (n_steps * n_grains),
            "wall_ns": 1e9 * wall / (n_steps * n_grains),
            "contacts_per_grain": contacts / n_grains,
            "capacity": state.pairs.nbr.size / n_grains,
            "pairs": state.pairs.nbr_start[n_grains] / n_grains,
            "length": state.length, "parts": parts,
            "floor_ns": floor_ns(state, max(40, n_steps // 4))}


def _tick_rate() -> float:
    """Cycle-counter ticks per second (engine/ticks.py), over 0.2 s."""
    from numba import njit

    from granwaves.engine.ticks import read_ticks

    @njit
    def now():
        return read_ticks()

    now()
    t0, k0 = time.perf_counter(), now()
    time.sleep(0.2)
    return (now() - k0) / (time.perf_counter() - t0)


def print_profile(rows: list[dict]) -> None:
    """The loop's parts (ns per particle-step on the core, from its cycle counter) and the
    floor of its forces and kick-drift beside them, per case."""
    from granwaves.engine.ticks import PART_NAMES, PT_FORCES, PT_KICK_DRIFT

    print("profile of the record phase, ns per particle-step (cycle counter); the floor of "
          "forces + kick-drift (engine_floor.py, CPU ns):")
    print(f"{'N':>6} " + " ".join(f"{name:>13}" for name in PART_NAMES)
          + f" {'sum':>6} {'floor':>6} {'(forces+kick-drift)/floor':>26}")
    for r in rows:
        hot = r["parts"][PT_FORCES] + r["parts"][PT_KICK_DRIFT]
        print(f"{r['n']:>6} " + " ".join(f"{x:>13.2f}" for x in r["parts"])
              + f" {sum(r['parts']):>6.2f} {r['floor_ns']:>6.2f} {hot / r['floor_ns']:>26.2f}")


def _kernel_costs(state, reps: int = 200) -> tuple[float, float]:
    """(CPU seconds of one neighbour rebuild, of the extra work of one sampling step) on a
    copy of `state`, each kernel called `reps` times inside numba."""
    from numba import njit

    from granwaves.engine.contacts import N_STATS, contact_stats
    from granwaves.engine.neighbours import build_neighbours
    from granwaves.engine.packed import packed_copy
    from granwaves.measure.sample import mode_projections, sample_grains

    @njit
    def rebuilds(reps, g, pr, p):
        for _ in range(reps):
            build_neighbours(pos=g.pos, rad=g.rad, mass=g.mass, n_free=p.n_free,
                             length=p.length, gap=p.gap, skin=p.skin,
                             damping_scale=p.damping_scale, pair_i=pr.pair_i, nbr=pr.nbr,
                             nbr_start=pr.nbr_start, hist=pr.hist, gam=pr.gam,
                             pos_build=g.pos_build, ghost_of=pr.ghost_of, n_ghost=0,
                             old_ghost_of=pr.ghost_of, n_old_ghost=0)

    @njit
    def samples(reps, g, pr, p, rec, kin):
        n = p.n_free
        stats = np.zeros(N_STATS)
        for _ in range(reps):
            contact_stats(kin=kin, pair_i=pr.pair_i, nbr=pr.nbr, n_pairs=pr.nbr_start[n],
                          hist=pr.hist, gam=pr.gam, length=p.length, kn=p.kn, kt=p.kt,
                          mu=p.friction, slab_lo=0.25 * p.gap, slab_hi=0.75 * p.gap,
                          stats=stats)
            sample_grains(pos=g.pos, vel=g.vel, spin=g.spin, rad=g.rad, mass=g.mass,
                          inertia=g.inertia, n_free=n, length=p.length, gap=p.gap,
                          slab_lo=0.25 * p.gap, slab_hi=0.75 * p.gap, slab_height=0.5 * p.gap,
                          prof=rec.prof, gs=rec.gs, accumulate=True)
            mode_projections(pos=g.pos, vel=g.vel, mass=g.mass, n_free=n, gap=p.gap,
                             out_x=rec.u_hat[0, :, 0], out_z=rec.u_hat[1, :, 0])

    st = copy.deepcopy(state)
    costs = []
    for kernel, args in ((rebuilds, (st.grains, st.pairs, st.params)),
                         (samples, (st.grains, st.pairs, st.params, st.record,
                                    packed_copy(st.grains, st.params, st.pairs, st.counters)[0]))):
        kernel(1, *args)  # compile
        best = math.inf
        for _ in range(3):
            c0 = time.process_time()
            kernel(reps, *args)
            best = min(best, (time.process_time() - c0) / reps)
        costs.append(best)
    return costs[0], costs[1]


def run_mix(n_grains: int, kn: float, transient: float, record: float,
            checkpoint_every: float, extra: dict) -> dict:
    """A real run's mix: simulate() of the cell with CPU time per stage (see the module
    docstring); returns the figures as a dict."""
    import granwaves.engine.run as run
    from granwaves.config import RunConfig
    from granwaves.io import write_netcdf

    cfg = RunConfig.from_dict({**PAPER, **extra, "n_grains": n_grains, "kn": kn,
                               "transient_strain": transient, "record_strain": record,
                               "checkpoint_every_strain": checkpoint_every})
    cpu: dict[str, float] = {}
    steps: dict[str, int] = {}
    rebuilds: dict[str, int] = {}
    final = {}

    def timed(name, func, per_phase=False):
        def wrapper(*args, **kwargs):
            key = f"{name} ({args[0].meta['phase']})" if per_phase else name
            step0, built0 = (args[0].counters.step, args[0].counters.n_rebuilds) \
                if per_phase else (0, 0)
            c0 = time.process_time()
            out = func(*args, **kwargs)
            cpu[key] = cpu.get(key, 0.0) + time.process_time() - c0
            if per_phase:
                steps[key] = steps.get(key, 0) + args[0].counters.step - step0
                rebuilds[key] = rebuilds.get(key, 0) + args[0].counters.n_rebuilds - built0
            if name == "run file (build_dataset)":
                final["state"] = args[1]
            return out
        return wrapper

    originals = {name: getattr(run, name) for name in
                 ("advance", "sort_grains", "save_checkpoint", "_correct_length",
                  "initial_state", "build_dataset")}
    run.advance = timed("step loop", originals["advance"], per_phase=True)
    run.sort_grains = timed("spatial sorts", originals["sort_grains"])
    run.save_checkpoint = timed("checkpoints", originals["save_checkpoint"])
    run._correct_length = timed("L corrections", originals["_correct_length"])
    run.initial_state = timed("packing (initial_state)", originals["initial_state"])
    run.build_dataset = timed("run file (build_dataset)", originals["build_dataset"])
    folder = tempfile.mkdtemp(prefix="gw-bench-run-")
    try:
        c0, w0 = time.process_time(), time.perf_counter()
        ds = run.simulate(cfg, checkpoint=os.path.join(folder, "run.ckpt.npz"),
                          progress=io.StringIO(), progress_every=10.0)
        c1 = time.process_time()
        write_netcdf(ds, os.path.join(folder, "run.nc"))
        cpu["run file (write_netcdf)"] = time.process_time() - c1
        total_cpu, total_wall = time.process_time() - c0, time.perf_counter() - w0
        peak_rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    finally:
        for name, func in originals.items():
            setattr(run, name, func)
        shutil.rmtree(folder, ignore_errors=True)
    sched = run.make_schedule(cfg)
    t_rebuild, t_sample = _kernel_costs(final["state"])
    phases = []
    for key in steps:
        phase = key.split("(")[1].rstrip(")")
        n_steps = steps[key]
        n_samples = n_steps // sched.n_sample
        loop = cpu[key]
        plain = loop - rebuilds[key] * t_rebuild - n_samples * t_sample
        phases.append({"phase": phase, "steps": n_steps, "rebuilds": rebuilds[key],
                       "ns": 1e9 * loop / (n_steps * n_grains),
                       "rebuild_ns": 1e9 * rebuilds[key] * t_rebuild / (n_steps * n_grains),
                       "sample_ns": 1e9 * n_samples * t_sample / (n_steps * n_grains),
                       "plain_ns": 1e9 * plain / (n_steps * n_grains)})
    loop_cpu = sum(cpu[k] for k in steps)
    return {"cfg": cfg, "total_cpu": total_cpu, "total_wall": total_wall, "cpu": cpu,
            "loop_cpu": loop_cpu, "phases": phases, "t_rebuild": t_rebuild,
            "t_sample": t_sample, "particle_steps": sched.total_steps * n_grains,
            "peak_rss_mb": peak_rss_mb,
            "kappa_n": ds.attrs["kappa_n"], "contacts": float(ds["n_contacts"].mean())}


def print_run_mix(r: dict) -> None:
    n = r["cfg"].n_grains
    ps = r["particle_steps"]
    print(f"run mix: N = {n}, kn = {r['cfg'].kn:g} (kappa_n {r['kappa_n']:.3g}), "
          f"{r['cfg'].growth_strain:g} + {r['cfg'].transient_strain:g} + "
          f"{r['cfg'].record_strain:g} strain, dt = {r['cfg'].time_step:.3g}, "
          f"{r['contacts'] / n:.2f} contacts per grain in the record")
    print(f"  whole run: {1e9 * r['total_cpu'] / ps:.1f} CPU ns per particle-step "
          f"({1e9 * r['total_wall'] / ps:.1f} wall), {r['total_cpu']:.1f} s CPU; "
          f"peak RSS {r['peak_rss_mb']:.0f} MB")
    print(f"  one rebuild {1e6 * r['t_rebuild']:.0f} us, one sampling step's extra work "
          f"{1e6 * r['t_sample']:.0f} us (final state)")
    print(f"  {'stage':>34} {'CPU s':>8} {'share':>7} {'ns/p-step':>10}")
    for key, seconds in sorted(r["cpu"].items(), key=lambda kv: -kv[1]):
        print(f"  {key:>34} {seconds:>8.2f} {100 * seconds / r['total_cpu']:>6.1f}% "
              f"{1e9 * seconds / ps:>10.2f}")
    other = r["total_cpu"] - sum(r["cpu"].values())
    print(f"  {'other (imports excluded)':>34} {other:>8.2f} "
          f"{100 * other / r['total_cpu']:>6.1f}% {1e9 * other / ps:>10.2f}")
    print(f"  {'phase':>10} {'steps':>9} {'rebuilds':>9} {'steps/rebuild':>13} "
          f"{'loop ns':>8} {'rebuilds':>9} {'samples':>8} {'plain steps':>12}")
    for ph in r["phases"]:
        print(f"  {ph['phase']:>10} {ph['steps']:>9} {ph['rebuilds']:>9} "
              f"{ph['steps'] / max(ph['rebuilds'], 1):>13.0f} {ph['ns']:>8.2f} "
              f"{ph['rebuild_ns']:>9.2f} {ph['sample_ns']:>8.2f} {ph['plain_ns']:>12.2f}")


def compile_times() -> tuple[float, float]:
    """(cold, cached) seconds to import the engine and run one tiny simulation's first step,
    each in a fresh interpreter, with an empty and then a warm numba cache."""
    code = ("import time; t = time.perf_counter();"
            "from granwaves.engine.run import compile_kernels; compile_kernels();"
            "print(time.perf_counter() - t)")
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
    parser.add_argument("--study", action="store_true",
                        help="the study's numerics (config/config.yaml's run_defaults: kn, "
                        "dt_fraction, neighbour_skin, ...) instead of the paper cell's; "
                        "H = 40 d up to 2000 grains, 80 d above, as the study's cells")
    parser.add_argument("--run", action="store_true",
                        help="a real run's mix instead of the record alone (simulate)")
    parser.add_argument("--kn", type=float, default=PAPER["kn"],
                        help=f"normal stiffness (default {PAPER['kn']:g}, the paper cell)")
    parser.add_argument("--transient", type=float, default=20.0,
                        help="run mode: transient strain (default 20)")
    parser.add_argument("--record", type=float, default=20.0,
                        help="run mode: recorded strain (default 20)")
    parser.add_argument("--checkpoint-every", type=float, default=20.0,
                        help="run mode: strain between checkpoints (default 20, the study's)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="another run parameter (value parsed as YAML); repeatable")
    args = parser.parse_args()
    import yaml

    extra = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            parser.error(f"--set {item!r}: allowed: KEY=VALUE")
        extra[key.strip()] = yaml.safe_load(value)
    if args.study:
        extra = {**study_numerics(), **extra}
        args.kn = extra.pop("kn")
    load = os.getloadavg()[0]
    print(f"load average (1 min) at start: {load:.2f}" + ("  (> 1.5: machine busy, numbers "
                                                           "pessimistic)" if load > 1.5 else ""))
    if not args.no_compile:
        cold, cached = compile_times()
        print(f"compile + first tiny run: cold cache {cold:.1f} s, warm cache {cached:.1f} s")
    if args.run:
        for n in [2000] if args.quick else args.sizes or [2000]:
            print_run_mix(run_mix(n, args.kn, args.transient, args.record,
                                  args.checkpoint_every, extra))
        print(f"load average (1 min) at end: {os.getloadavg()[0]:.2f}")
        return
    cases = [2000] if args.quick else args.sizes or [500, 2000, 8000, 32000]
    print(f"{'N':>6} {'steps':>8} {'cpu ns/p-step':>14} {'wall ns/p-step':>15} "
          f"{'contacts/grain':>15} {'pairs/grain':>12} {'capacity':>9} {'L [d]':>8}")
    rows = []
    for n in cases:
        # the study's cells: H = 40 d up to 2000 grains, 80 d above
        cell = {"gap_height": 80.0} if args.study and n > 2000 else {}
        r = time_case(n, args.kn, args.particle_steps, {**extra, **cell})
        rows.append(r)
        print(f"{r['n']:>6} {r['steps']:>8} {r['cpu_ns']:>14.1f} {r['wall_ns']:>15.1f} "
              f"{r['contacts_per_grain']:>15.2f} {r['pairs']:>12.2f} {r['capacity']:>9.0f} "
              f"{r['length']:>8.1f}",
              flush=True)
    print_profile(rows)
    if len(rows) > 1:
        cpu = [r["cpu_ns"] for r in rows]
        print(f"max / min cpu ns per particle-step over N: {max(cpu) / min(cpu):.2f} "
              "(flat within 1.5 required)")
    print(f"load average (1 min) at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
