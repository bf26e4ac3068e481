"""The engine against an earlier commit of itself: after/before CPU time per particle-step
on the same configs at the study's settings, run alternately in one go.

    .venv/bin/python benchmarks/engine_ab.py --before 34a62ec          # 2000 and 8000 grains
    .venv/bin/python benchmarks/engine_ab.py --before 34a62ec --jobs 2 # two side by side (-j2)

`--before` is checked out into a temporary git worktree; each reading is a fresh process
that imports granwaves from one tree (this one: "after"), prepares the study's reference
cell (config/config.yaml's run_defaults at phi 0.78: kn 1e5, dt_fraction 0.08, skin 0.3 d;
H = 40 d at 2000 grains, 80 d at 8000), and times its record phase on process CPU time.
Readings alternate before, after, before, after...; with --jobs 2 each reading runs two
processes side by side (the study's two jobs), and their mean is the reading. Prints each
reading, then per N the median of each side and after/before. The machine's own speed
drifts by up to ~25 % within an hour (BENCHMARKS.md): only ratios of alternated readings
are compared.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import sys, time
from granwaves.config import RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.run import prepared_state
import yaml
n, particle_steps, study = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
with open(study) as fh:
    defaults = yaml.safe_load(fh)["run_defaults"]
keys = ("kn", "kt_ratio", "restitution", "friction", "dt_fraction", "shear_rate",
        "samples_per_strain", "neighbour_skin", "n_modes")
cfg = RunConfig.from_dict({**{k: defaults[k] for k in keys if k in defaults},
                           "n_grains": n, "gap_height": 40.0 if n <= 2000 else 80.0,
                           "phi": 0.78, "growth_strain": 2.0, "transient_strain": 3.0,
                           "record_strain": 1000.0, "checkpoint_every_strain": 0.0})
state, _ = prepared_state(cfg, "record")
advance(state, 500, cfg.shear_rate, cfg.contact_duration)
steps = max(1, int(particle_steps / n))
c0 = time.process_time()
advance(state, steps, cfg.shear_rate, cfg.contact_duration)
print(1e9 * (time.process_time() - c0) / (steps * n))
"""


def reading(src: Path, n: int, particle_steps: float, jobs: int, env: dict) -> float:
    """Mean CPU ns per particle-step of `jobs` processes side by side importing src."""
    env = {**env, "PYTHONPATH": str(src)}
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, str(n), str(particle_steps),
                               str(ROOT / "config" / "config.yaml")],
                              env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(jobs)]
    values = []
    for p in procs:
        out, _ = p.communicate()
        if p.returncode != 0:
            raise SystemExit(f"a reading with {src} failed (exit status {p.returncode})")
        values.append(float(out.split()[-1]))
    return statistics.fmean(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", required=True, help="git revision of the engine before")
    parser.add_argument("--sizes", type=int, nargs="+", default=[2000, 8000], metavar="N")
    parser.add_argument("--rounds", type=int, default=3, help="readings per side (default 3)")
    parser.add_argument("--jobs", type=int, default=1, help="processes side by side (1 or 2)")
    parser.add_argument("--particle-steps", type=float, default=6e7,
                        help="particle-steps timed per reading (default 6e7)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="gw-ab-") as tmp:
        tree = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree),
                        args.before], check=True, capture_output=True)
        try:
            sides = {"before": tree / "src", "after": ROOT / "src"}
            # each tree its own numba cache (the kernels differ), compiled before timing
            envs = {name: {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / f"numba-{name}")}
                    for name in sides}
            print(f"before = {args.before}, after = this tree; {args.jobs} job(s) at a time; "
                  f"load average at start {os.getloadavg()[0]:.2f}")
            for name, src in sides.items():
                reading(src, 400, 4e5, 1, envs[name])
            results = {(name, n): [] for name in sides for n in args.sizes}
            for r in range(args.rounds):
                for n in args.sizes:
                    for name, src in sides.items():
                        ns = reading(src, n, args.particle_steps, args.jobs, envs[name])
                        results[name, n].append(ns)
                        print(f"  round {r + 1} N = {n:>5} {name:>6}: {ns:6.2f} CPU ns per "
                              "particle-step", flush=True)
            print(f"load average at end {os.getloadavg()[0]:.2f}")
            for n in args.sizes:
                b = statistics.median(results["before", n])
                a = statistics.median(results["after", n])
                print(f"N = {n:>5}: before {b:6.2f}, after {a:6.2f} ns per particle-step; "
                      f"after/before = {a / b:.3f}")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(tree)], check=False, capture_output=True)


if __name__ == "__main__":
    main()
