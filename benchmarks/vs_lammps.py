"""granwaves against LAMMPS on the same 2D Couette cell, in one invocation (docs/engine.md,
"Acceptance targets").

    .venv-bench/bin/python benchmarks/vs_lammps.py [--set key=value ...] [--ranks 1 2]

Both codes run the same cell: the same N free grains with the same diameters, the same cell
length L and gap H (wall-grain centre lines at z = 0 and z = H, rows of glued grains moved
at -V/2 and +V/2), the same contact law (linear normal spring with a restitution-set
dashpot, the total normal force clamped repulsive; tangential linear spring with history,
kt = kt_ratio kn, Coulomb cap mu_p F_n), no gravity, the same time step, the same number of
steps and the same sampling. Printed: ns per particle-step of each code (particle = free
grain, the engine's convention) and their ratio; peak resident memory; the steady-state wall
pressure P and friction mu = tau / P of each, with block standard errors and the sample
fluctuation, and whether they agree (a physics cross-check of the two implementations).

Protocol. granwaves prepares the cell (`granwaves.engine.run.prepared_state`: packing,
growth, transient with the cell length fed back onto the target bulk phi). That state, with
its positions, velocities, spins, diameters, wall grains and cell length, is the initial
configuration of both codes: it is written as a LAMMPS data file (the gap along LAMMPS's
y axis; the tangential contact history is not carried over, which LAMMPS rebuilds within
one contact time). From it granwaves (`advance`) and LAMMPS each run the record: the same
number of steps of the same dt, sampled at the same interval (each sample the mean over
the steps since the previous one). Only these steps are timed.

LAMMPS model (pair_style granular, benchmarks/lammps/couette.in): `hooke kn e_L` with
`damping coeff_restitution` sets gamma_n = 2 zeta_L sqrt(m* kn) per pair with the textbook
zeta_L(e_L) = -ln e_L / sqrt(pi^2 + ln^2 e_L); by default LAMMPS does NOT clamp the normal
force (it may turn attractive at the end of a contact, and the Coulomb limit then uses its
absolute value). With `limit_damping` the total normal force is clamped at zero, as in
granwaves, and then e_L must be chosen so that zeta_L(e_L) equals granwaves's clamped
damping ratio zeta(e): e_L = exp(-pi zeta / sqrt(1 - zeta^2)). No e_L exists for zeta >= 1,
i.e. e <= exp(-2) ~ 0.135 with the clamp: LAMMPS's hooke + coeff_restitution cannot
represent the paper's e = 0.1. A two-disc check (benchmarks/lammps/two_disc.in) measures
the e that LAMMPS returns, with and without the mapping, before the cell runs.
Remaining differences: LAMMPS uses the half-step normal for the normal velocity and the
lever arm r_i - delta/2 for the torque (granwaves: r_i).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granwaves.analysis.blocks import from_blocks
from granwaves.analysis.series import block_slices
from granwaves.binary_collision import damping_ratio
from granwaves.config import ConfigError, RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.output import build_dataset
from granwaves.engine.run import prepared_state
from granwaves.engine.schedule import Schedule
from granwaves.engine.state import State
from granwaves.io import write_netcdf

LAMMPS_INPUTS = Path(__file__).resolve().parent / "lammps"
#: Wall-grain density relative to the free grains': the reduced mass of a grain-wall
#: contact is then the grain's mass to a relative 1e-12, as for an infinitely heavy wall.
WALL_DENSITY = 1.0e12
#: The benchmark's cell: the paper's (docs/model.md, "The DEM model") as benchmarks/engine.py times
#: it (kn = 1e6,
#: kappa_n ~ 1e4), with a transient and record long enough for a steady P and mu; any
#: RunConfig field can be changed with --set.
# The numerics of BENCHMARKS.md's engine figures (dt = t_c/50, skin 0.1 d), not the schema
# defaults (the study's 0.08 and 0.3 d), so that the figures stay comparable.
BENCH_CONFIG = {"kn": 1.0e6, "transient_strain": 20.0, "record_strain": 20.0,
                "checkpoint_every_strain": 0.0, "dt_fraction": 0.02, "neighbour_skin": 0.1}
#: Samples compared one by one at the start of the record, where the two trajectories from
#: the same state have not yet decorrelated (a direct check of the contact law's mapping).
EARLY_SAMPLES = 5
#: Two means "agree" when they differ by less than this many combined standard errors.
AGREEMENT_SIGMAS = 3.0
#: Blocks for the standard errors of P and mu (each block spans record_strain / N_BLOCKS).
N_BLOCKS = 5


# ---------------------------------------------------------------------- contact-law mapping
def lammps_restitution(restitution: float) -> float:
    """e_L to give LAMMPS's hooke + coeff_restitution + limit_damping so that its clamped
    collision returns `restitution` (see the module docstring)."""
    zeta = damping_ratio(restitution)
    if zeta >= 1.0:
        raise ConfigError([f"restitution: {restitution!r} needs the damping ratio "
                           f"{zeta:.4g} >= 1, which LAMMPS's coeff_restitution damping cannot "
                           "set; allowed for this benchmark: restitution > exp(-2) = 0.1353"])
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


# ---------------------------------------------------------------------- running LAMMPS
def lammps_command(ranks: int) -> list[str]:
    """`lmp` of the environment this script runs in (lammps[mpi]), under mpiexec if ranks > 1."""
    bindir = Path(sys.executable).parent
    lmp = shutil.which("lmp", path=str(bindir)) or shutil.which("lmp")
    if lmp is None:
        raise SystemExit("no `lmp` found: install the bench extra (python3 -m venv "
                         ".venv-bench && .venv-bench/bin/pip install -e '.[bench]')")
    if ranks == 1:
        return [lmp]
    mpiexec = shutil.which("mpiexec", path=str(bindir)) or shutil.which("mpiexec")
    if mpiexec is None:
        raise SystemExit("no `mpiexec` found for --ranks > 1 (lammps[mpi] provides one)")
    return [mpiexec, "-n", str(ranks), lmp]


def run_lammps(script: str, variables: dict[str, object], workdir: Path, ranks: int = 1,
               log_name: str = "log.lammps") -> str:
    """Run benchmarks/lammps/<script> with `-var` variables in workdir; return its log text."""
    cmd = lammps_command(ranks) + ["-in", str(LAMMPS_INPUTS / script), "-log", log_name,
                                   "-screen", "none", "-nocite"]
    for name, value in variables.items():
        cmd += ["-var", name, str(value)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, env=env)
    log_path = workdir / log_name
    text = log_path.read_text() if log_path.exists() else ""
    if proc.returncode != 0 or "ERROR" in text:
        tail = "\n".join((text or proc.stdout + proc.stderr).splitlines()[-15:])
        raise RuntimeError(f"LAMMPS failed ({' '.join(cmd[:3])} ... {script}):\n{tail}")
    return text


def loop_seconds(log_text: str) -> list[tuple[float, int, int]]:
    """(wall seconds, steps, atoms) of every `run` in a LAMMPS log."""
    pattern = r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms"
    return [(float(t), int(s), int(a)) for t, s, a in re.findall(pattern, log_text)]


def check_restitution(cfg: RunConfig, workdir: Path) -> list[dict]:
    """Two-disc collisions in LAMMPS at the run's dt: the e returned for the lightest pair,
    the lightest-heaviest pair and a grain on a wall grain, with LAMMPS's default (e passed
    as is, force not clamped) and with the clamp and the mapped e_L."""
    d_lo, d_hi = cfg.diameter_min, cfg.diameter_max
    pairs = [("lightest pair", d_lo, d_lo, 1.0), ("lightest-heaviest", d_lo, d_hi, 1.0),
             ("grain on wall grain", d_lo, cfg.wall_grain_diameter, WALL_DENSITY)]
    settings = [("default (no clamp, e as given)", "", cfg.restitution),
                ("limit_damping + mapped e_L", "limit_damping",
                 lammps_restitution(cfg.restitution))]
    # The discs start 0.01 d apart and close at speed 1; the slowest of these contacts (a
    # grain on a wall grain, reduced mass 2x the lightest pair's) lasts sqrt(2) t_c.
    steps = int(math.ceil((0.01 + 2.0 * math.sqrt(2.0) * cfg.contact_duration)
                          / cfg.time_step))
    rows = []
    for name, d1, d2, rho2 in pairs:
        for label, limit, e_l in settings:
            text = run_lammps("two_disc.in", {
                "kn": cfg.kn, "e_lammps": repr(e_l), "kt": cfg.kt, "mu": cfg.friction,
                "limit": limit, "d1": d1, "d2": d2, "rho1": 1.0, "rho2": rho2, "v0": 0.5,
                "dt": repr(cfg.time_step), "steps": steps}, workdir, log_name="two_disc.log")
            found = re.search(r"^RESTITUTION (\S+)", text, re.M)
            rows.append({"pair": name, "lammps_setting": label, "e_lammps": e_l,
                         "target": cfg.restitution, "measured": float(found.group(1))})
    return rows


def _num(value) -> str:
    """A float as LAMMPS reads it, to full precision."""
    return repr(float(value))


def write_lammps_data(path: Path, cell: dict) -> int:
    """LAMMPS data file (atom_style sphere, 2D: granwaves's z is LAMMPS's y) of a cell.

    cell: length, gap [d]; pos [N, 2], vel [N, 2], spin [N], diameter [N] of the free
    grains; wall_pos [N_wall, 2], wall_diameter [N_wall], wall_speed (V/2). Types: 1 free,
    2 bottom wall (the z = 0 line, moving at -V/2), 3 top wall (z = H, +V/2).
    Returns the number of atoms.
    """
    length, gap, half_v = cell["length"], cell["gap"], cell["wall_speed"]
    wall_type = np.where(cell["wall_pos"][:, 1] < 0.5 * gap, 2, 3)
    types = np.concatenate([np.ones(len(cell["diameter"]), int), wall_type])
    diam = np.concatenate([cell["diameter"], cell["wall_diameter"]])
    pos = np.concatenate([cell["pos"], cell["wall_pos"]])
    vel = np.concatenate([cell["vel"], np.column_stack(
        [np.where(wall_type == 2, -half_v, half_v), np.zeros(wall_type.size)])])
    spin = np.concatenate([cell["spin"], np.zeros(wall_type.size)])
    n_atoms = types.size
    margin = 2.0 * float(diam.max())
    lines = ["granwaves prepared cell", "", f"{n_atoms} atoms", "3 atom types", "",
             f"0.0 {_num(length)} xlo xhi", f"{_num(-margin)} {_num(gap + margin)} ylo yhi",
             "-0.5 0.5 zlo zhi", "", "Atoms # sphere", ""]
    # id type diameter density x y z (density: reset by couette.in with set density/disc)
    lines += [f"{k + 1} {types[k]} {_num(diam[k])} 1.0 {_num(pos[k, 0] % length)} "
              f"{_num(pos[k, 1])} 0.0" for k in range(n_atoms)]
    # id vx vy vz wx wy wz (granwaves's spin is the rotation rate about the plane's normal)
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {_num(vel[k, 0])} {_num(vel[k, 1])} 0.0 0.0 0.0 {_num(spin[k])}"
              for k in range(n_atoms)]
    path.write_text("\n".join(lines) + "\n")
    return n_atoms


def run_lammps_cell(cfg: RunConfig, data: Path, record_steps: int, sample_steps: int,
                    ranks: int, workdir: Path) -> dict:
    """Shear the cell of `data` in LAMMPS; return timings and the wall-stress series."""
    walls = workdir / f"walls_{ranks}.dat"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)  # CPU time only: a forked child's
    t0 = time.perf_counter()                               # maxrss starts at the parent's
    text = run_lammps("couette.in", {
        "data": data.name, "rho": 1.0, "rho_wall": WALL_DENSITY, "kn": cfg.kn,
        "e_lammps": repr(lammps_restitution(cfg.restitution)), "kt": cfg.kt,
        "mu": cfg.friction, "v_half": repr(0.5 * cfg.wall_velocity),
        "dt": repr(cfg.time_step), "skin": cfg.neighbour_skin, "steps_transient": 0,
        "steps_record": record_steps, "every": sample_steps, "walls_file": walls.name},
        workdir, ranks=ranks, log_name=f"couette_{ranks}.log")
    wall_seconds = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    loops = loop_seconds(text)
    if [steps for _, steps, _ in loops] != [0, record_steps]:
        raise RuntimeError(f"unexpected LAMMPS runs {loops} for {record_steps} steps")
    series = np.loadtxt(walls, comments="#", ndmin=2)
    loop = loops[-1][0]
    return {
        "ranks": ranks, "atoms": loops[-1][2], "steps": record_steps, "loop_seconds": loop,
        "process_seconds": wall_seconds,
        "cpu_seconds": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
        "ns_per_particle_step": 1e9 * loop / (record_steps * cfg.n_grains),
        "cpu_ns_per_particle_step": 1e9 * (after.ru_utime + after.ru_stime - before.ru_utime
                                           - before.ru_stime) / (record_steps * cfg.n_grains),
        "peak_rss_mb": float(re.findall(r"Maximum resident set size: ([0-9.]+) Mbyte",
                                        text)[-1]),
        "pressure": series[:, 1:3].mean(axis=1),
        "shear_stress": series[:, 3:5].mean(axis=1),
        "pressure_bottom_top": series[:, 1:3].mean(axis=0).tolist(),
    }


# ---------------------------------------------------------------------- granwaves
def prepare_cell(cfg: RunConfig) -> tuple[State, Schedule, dict]:
    """granwaves's prepared state at the start of the record, and its cell (for LAMMPS)."""
    state, sched = prepared_state(cfg, "record")
    n = state.n_free
    g = state.grains
    cell = {"length": state.length, "gap": cfg.gap_height, "wall_speed": 0.5 * cfg.wall_velocity,
            "pos": g.pos[:n].copy(), "vel": g.vel.copy(), "spin": g.spin.copy(),
            "diameter": g.diameter.copy(), "wall_pos": g.pos[n:].copy(),
            "wall_diameter": 2.0 * g.rad[n:]}
    return state, sched, cell


def run_granwaves(cfg: RunConfig, state: State, sched: Schedule, workdir: Path) -> dict:
    """The record of cfg from the prepared state, timed (numba compiled by the preparation)."""
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0, c0 = time.perf_counter(), time.process_time()
    advance(state, sched.record_steps, cfg.shear_rate, cfg.contact_duration)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    run = build_dataset(cfg, state, sched)
    path = workdir / "granwaves_run.nc"
    write_netcdf(run, path)
    return {
        "steps": sched.record_steps, "loop_seconds": wall, "cpu_seconds": cpu,
        "ns_per_particle_step": 1e9 * wall / (sched.record_steps * cfg.n_grains),
        "cpu_ns_per_particle_step": 1e9 * cpu / (sched.record_steps * cfg.n_grains),
        "peak_rss_mb": max(rss0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024.0,
        "run_file_mb": path.stat().st_size / 1e6,
        "phi_bulk": float(run.attrs["phi_bulk"]), "stationary": int(run.attrs["stationary"]),
        "pressure": run["pressure"].values, "shear_stress": run["shear_stress"].values,
        "pressure_bottom_top": [float(run["pressure_bottom"].mean()),
                                float(run["pressure_top"].mean())],
    }


# ---------------------------------------------------------------------- statistics
def steady_state(pressure: np.ndarray, shear_stress: np.ndarray) -> dict:
    """Mean P and mu = <tau> / <P> with block standard errors; the stationarity check
    (first half against second half of the record); the sample fluctuations (standard
    deviations of the samples) of P and tau."""
    slices = block_slices(pressure.size, N_BLOCKS, 10, "a block mean of the wall stresses")
    p_blocks = np.array([pressure[s].mean() for s in slices])
    mu_blocks = np.array([shear_stress[s].mean() / pressure[s].mean() for s in slices])
    p = from_blocks(p_blocks, "block mean of the wall pressure", "rho d^2 gamma_dot^2")
    mu = from_blocks(mu_blocks, "block mean tau / block mean P", "1",
                     value=shear_stress.mean() / pressure.mean())
    half = pressure.size // 2
    return {"P": p.value, "P_stderr": p.stderr, "P_fluctuation": float(pressure.std()),
            "mu": mu.value, "mu_stderr": mu.stderr,
            "tau_fluctuation": float(shear_stress.std()),
            "P_halves": [float(pressure[:half].mean()), float(pressure[half:].mean())],
            "mu_halves": [float(shear_stress[:half].mean() / pressure[:half].mean()),
                          float(shear_stress[half:].mean() / pressure[half:].mean())]}


def agreement(a: dict, b: dict, key: str) -> dict:
    """Difference of two estimates in units of their combined standard error."""
    diff = a[key] - b[key]
    sigma = math.hypot(a[f"{key}_stderr"], b[f"{key}_stderr"])
    return {"difference": diff, "relative": diff / b[key], "sigmas": abs(diff) / sigma,
            "agree": bool(abs(diff) < AGREEMENT_SIGMAS * sigma)}


# ---------------------------------------------------------------------- main
def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="RunConfig override (value parsed as YAML); defaults: "
                        f"{BENCH_CONFIG} on top of RunConfig's")
    p.add_argument("--ranks", type=int, nargs="+", default=[1],
                   help="MPI rank counts for LAMMPS (1: the per-core figure)")
    p.add_argument("--workdir", type=Path, default=None,
                   help="keep the LAMMPS inputs, logs and run file here (default: temporary)")
    p.add_argument("--json", type=Path, default=None, help="also write the figures here")
    return p.parse_args(argv)


def build_config(overrides: list[str]) -> RunConfig:
    import yaml

    values = dict(BENCH_CONFIG)
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ConfigError([f"--set {item!r}: allowed form is key=value"])
        values[key.strip()] = yaml.safe_load(raw)
    return RunConfig.from_dict(values)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    cfg = build_config(args.set)
    lammps_restitution(cfg.restitution)  # refuse an e LAMMPS cannot represent, before work
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="vs_lammps."))
    workdir.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()
    print(f"vs_lammps: {cfg.n_grains} grains, H = {cfg.gap_height} d, phi = {cfg.phi}, "
          f"kn = {cfg.kn:g}, e = {cfg.restitution}, mu_p = {cfg.friction}, "
          f"dt = {cfg.time_step:.4g}; load average {load[0]:.2f} at start; {workdir}")

    print("\nrestitution returned by LAMMPS (two-disc collisions at the run's dt):")
    e_rows = check_restitution(cfg, workdir)
    for row in e_rows:
        print(f"  {row['pair']:21s} {row['lammps_setting']:31s} e_L = {row['e_lammps']:.4f}"
              f" -> e = {row['measured']:.4f} (target {row['target']})")

    print("\ngranwaves: preparing the cell (growth + transient) ...", flush=True)
    state, sched, cell = prepare_cell(cfg)
    data = workdir / "cell.data"
    write_lammps_data(data, cell)
    print(f"  cell length {cell['length']:.4f} d, {cfg.n_grains} free + "
          f"{len(cell['wall_diameter'])} wall grains; record: {sched.record_steps} steps "
          f"({cfg.record_strain:g} strain), a sample every {sched.n_sample}", flush=True)
    print("granwaves: record ...", flush=True)
    results = {"granwaves": run_granwaves(cfg, state, sched, workdir)}
    for ranks in args.ranks:
        print(f"LAMMPS, {ranks} MPI rank(s): record ...", flush=True)
        results[f"lammps_{ranks}"] = run_lammps_cell(cfg, data, sched.record_steps,
                                                     sched.n_sample, ranks, workdir)
    load_end = os.getloadavg()

    gw = results["granwaves"]
    print(f"\nrecord of {gw['steps']} steps of dt = {cfg.time_step:.4g} from the same state "
          f"(bulk phi {gw['phi_bulk']:.4f}); load average {load_end[0]:.2f} at the end")
    print("ns per particle-step (free grains) in wall time and in CPU time (all ranks):")
    print(f"{'code':10s} {'wall ns':>8s} {'CPU ns':>7s} {'CPU s':>7s} {'RSS MB':>7s} "
          f"{'P':>15s} {'mu':>16s}   P halves / mu halves")
    summary = {}
    for name, res in results.items():
        st = steady_state(res["pressure"], res["shear_stress"])
        summary[name] = {k: v for k, v in res.items() if not isinstance(v, np.ndarray)}
        summary[name].update(st)
        print(f"{name:10s} {res['ns_per_particle_step']:8.1f} "
              f"{res['cpu_ns_per_particle_step']:7.1f} {res['cpu_seconds']:7.1f} "
              f"{res['peak_rss_mb']:7.0f} {st['P']:8.2f} ± {st['P_stderr']:4.2f} "
              f"{st['mu']:9.4f} ± {st['mu_stderr']:.4f}   "
              f"{st['P_halves'][0]:.1f} {st['P_halves'][1]:.1f} / "
              f"{st['mu_halves'][0]:.3f} {st['mu_halves'][1]:.3f}")
    print(f"(± block standard errors of {N_BLOCKS} blocks; sample fluctuations of P, tau: "
          + ", ".join(f"{n} {summary[n]['P_fluctuation']:.1f}, "
                      f"{summary[n]['tau_fluctuation']:.1f}" for n in summary) + ")")
    print(f"granwaves run file: {gw['run_file_mb']:.2f} MB")
    for name, res in results.items():
        print(f"first {EARLY_SAMPLES} samples of P, {name:10s}: "
              + " ".join(f"{v:8.2f}" for v in res["pressure"][:EARLY_SAMPLES]))
    for ranks in args.ranks:
        lmp = summary[f"lammps_{ranks}"]
        ratio = lmp["ns_per_particle_step"] / gw["ns_per_particle_step"]
        cpu_ratio = lmp["cpu_ns_per_particle_step"] / gw["cpu_ns_per_particle_step"]
        agree = {key: agreement(summary["granwaves"], lmp, key) for key in ("P", "mu")}
        lmp["speed_ratio"], lmp["cpu_ratio"], lmp["agreement"] = ratio, cpu_ratio, agree
        print(f"LAMMPS ({ranks} rank(s)) / granwaves (1 thread): {ratio:.2f}x in wall time, "
              f"{cpu_ratio:.2f}x in CPU time; "
              + "; ".join(f"{k}: granwaves - LAMMPS = {v['difference']:+.4g} "
                          f"({100 * v['relative']:+.2f} %, {v['sigmas']:.1f} sigma, "
                          f"{'agree' if v['agree'] else 'DISAGREE'})" for k, v in agree.items()))
    if args.json:
        meta = {"config": cfg.to_dict(), "load_average_start": load,
                "load_average_end": load_end,
                "machine": platform.processor() or platform.machine(),
                "restitution_check": e_rows}
        args.json.write_text(json.dumps({**meta, **summary}, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
