"""Wall and CPU time of a finished (or partly finished) `snakemake -j2` study, measured.

    .venv/bin/python benchmarks/workflow_time.py [WORKDIR]     # WORKDIR: where snakemake ran

Reads Snakemake's job records (.snakemake/metadata: start and end of the job that made each
output), every run file's step and grain counts, and the simulate logs (a job that resumed
from a checkpoint says at which step). For each simulate job: its own rate, ns per free
particle-step under the load it ran with (-j2: two runs share the two cores). Then the
study's cost as if every run had gone uninterrupted at its measured rate: CPU time, and the
wall time of `-j2` (CPU / 2, plus the other jobs), beside the wall span actually observed
(first job start to last job end, interruptions included).
"""

from __future__ import annotations

import argparse
import base64
import json
import re
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.progress import last_attempt

RESUME = re.compile(r"resuming from .* at step (\d+)")


def job_records(workdir: Path) -> dict[str, dict]:
    """{output path: metadata record} of every job Snakemake recorded."""
    records = {}
    for file in (workdir / ".snakemake" / "metadata").iterdir():
        try:
            name = base64.urlsafe_b64decode(file.name).decode()
        except ValueError:
            continue
        records[name] = json.loads(file.read_text())
    return records


def simulate_jobs(workdir: Path, records: dict[str, dict]) -> list[dict]:
    jobs = []
    for out, rec in sorted(records.items()):
        if rec.get("rule") != "simulate" or not (workdir / out).exists():
            continue
        with xr.open_dataset(workdir / out) as ds:
            n_steps, n_free = int(ds.attrs["n_steps"]), int(ds.attrs["n_free_grains"])
        # <root>/runs/<run>/run.nc, its log <root>/logs/simulate/<run>.log
        root, _, run = out.removesuffix("/run.nc").partition("/runs/")
        log = workdir / root / "logs" / "simulate" / f"{run}.log"
        # the job recorded is the last attempt (restarts append to the log)
        attempt = last_attempt(log.read_text()) if log.exists() else None
        resumed = RESUME.search(attempt.resumed) if attempt and attempt.resumed else None
        own_steps = n_steps - (int(resumed.group(1)) if resumed else 0)
        seconds = rec["endtime"] - rec["starttime"]
        jobs.append({"run": run,
                     "particle_steps": n_steps * n_free, "seconds": seconds,
                     "resumed": resumed is not None,
                     "ns": seconds / (own_steps * n_free) * 1e9})
    return jobs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", nargs="?", default=".")
    workdir = Path(parser.parse_args().workdir)
    records = job_records(workdir)
    jobs = simulate_jobs(workdir, records)
    if not jobs:
        raise SystemExit(f"{workdir}: no finished simulate job recorded")
    print(f"{'run':70s} {'Gps':>7s} {'min':>7s} {'ns/ps':>6s}")
    for j in jobs:
        print(f"{j['run']:70s} {j['particle_steps'] / 1e9:7.2f} {j['seconds'] / 60:7.1f} "
              f"{j['ns']:6.1f}{'  (resumed: its own part)' if j['resumed'] else ''}")
    cpu = sum(j["particle_steps"] * j["ns"] * 1e-9 for j in jobs)
    other = sum(r["endtime"] - r["starttime"] for r in records.values()
                if r.get("rule") not in ("simulate", None) and "endtime" in r)
    starts = [r["starttime"] for r in records.values() if "starttime" in r]
    ends = [r["endtime"] for r in records.values() if "endtime" in r]
    total_ps = sum(j["particle_steps"] for j in jobs)
    print(f"\n{len(jobs)} runs, {total_ps / 1e9:.1f} G free-particle-steps; rate under -j2: "
          f"median {np.median([j['ns'] for j in jobs]):.1f} ns per particle-step "
          f"({min(j['ns'] for j in jobs):.1f}-{max(j['ns'] for j in jobs):.1f})")
    print(f"uninterrupted at the measured rates: {cpu / 3600:.2f} CPU-hours of DEM, "
          f"{other / 3600:.2f} h of other jobs -> snakemake -j2 wall ~ "
          f"{(cpu / 2 + other / 2) / 3600:.2f} h")
    print(f"observed span (first start to last end, interruptions included): "
          f"{(max(ends) - min(starts)) / 3600:.2f} h")


if __name__ == "__main__":
    main()
