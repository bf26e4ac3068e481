"""The convergence table of the numerical parameters (time step, normal stiffness).

    .venv/bin/python benchmarks/convergence.py results            # Markdown table

Reads the per-run analysis files of a study run with config/convergence.yaml
(<results>/runs/{spontaneous,forced}/**/analysis.nc), groups the runs by (phi, kn), and
prints per setting: P / (rho d^2 gamma_dot_bulk^2), mu, phi_bulk, the wall slip
1 - gamma_dot_bulk / (V/H), omega_0 / gamma_dot_bulk and Q of mode 1 (damped-oscillator fit
of the u_hat_z spectrum), and |chi_z| sqrt(rho P) / d and its phase at the single forcing
tone (at the reference run's omega_0). Errors are the analysis' block standard errors.

The criterion, fixed before the runs were made: a setting is converged when each observable
lies within 2 combined standard errors, 2 sqrt(s^2 + s_ref^2), of the most resolved setting
of its series (dt_fraction 0.02 at the same phi and kn for the time step; the stiffest kn at
the same phi and dt_fraction for the stiffness). The wall slip has no block error; it is
compared within 0.01 absolute. Each row names the observables that fail the criterion.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import xarray as xr

SLIP_TOLERANCE = 0.01
N_SIGMA = 2.0
# Columns of the table: spontaneous-run observables, then the forced tone's response.
SPONTANEOUS = ("reduced_pressure", "mu", "phi_bulk", "slip", "omega0", "quality")
FORCED = ("response_z", "phase_z")


def _attrs(file: Path) -> dict:
    with xr.open_dataset(file) as ds:
        out = dict(ds.attrs)
        if "tone" in ds.dims:
            sel = ds.sel(component="z").isel(tone=0)
            p = float(ds.attrs["pressure"])
            out["response_z"] = float(sel["chi_amplitude"]) * math.sqrt(p)
            out["response_z_stderr"] = float(sel["chi_amplitude_stderr"]) * math.sqrt(p)
            out["phase_z"] = float(sel["phase"])
            out["phase_z_stderr"] = float(sel["phase_stderr"])
    return out


def spontaneous_row(a: dict) -> dict:
    """Observables (value, stderr) of one spontaneous run's analysis attributes."""
    rate = float(a["shear_rate_bulk"])
    return {
        "reduced_pressure": (a["pressure"] / rate**2, a["pressure_stderr"] / rate**2),
        "mu": (a["mu"], a["mu_stderr"]),
        "phi_bulk": (a["phi_bulk"], math.nan),
        "slip": (1.0 - rate / float(a["shear_rate_nominal"]), math.nan),
        "omega0": (a["omega0_oscillator"] / rate, a["omega0_oscillator_stderr"] / rate),
        "quality": (a["quality_oscillator"], a["quality_oscillator_stderr"]),
    }


def forced_row(a: dict) -> dict:
    return {k: (a[k], a[f"{k}_stderr"]) for k in FORCED}


def failures(row: dict, ref: dict) -> list[str]:
    """Observables of `row` outside the criterion against `ref` (module docstring)."""
    bad = []
    for key, (value, err) in row.items():
        ref_value, ref_err = ref[key]
        if key == "slip":
            if abs(value - ref_value) > SLIP_TOLERANCE:
                bad.append(key)
            continue
        if key == "phi_bulk":
            continue  # a measured state, not an observable of the numerics: shown only
        combined = math.hypot(err, ref_err)
        if not math.isfinite(value) or abs(value - ref_value) > N_SIGMA * combined:
            bad.append(key)
    return bad


def collect(root: Path) -> dict:
    """{(phi, kn, dt_fraction): {observable: (value, stderr)}} over both studies."""
    table: dict = {}
    for study, row_of in (("spontaneous", spontaneous_row), ("forced", forced_row)):
        for file in sorted((root / "runs" / study).rglob("analysis.nc")):
            a = _attrs(file)
            cfg = json.loads(a["config_json"])
            key = (float(cfg["phi"]), float(cfg["kn"]), float(cfg["dt_fraction"]))
            table.setdefault(key, {}).update(row_of(a))
    return table


def fmt(value: float, err: float) -> str:
    if not math.isfinite(err):
        return f"{value:.4g}"
    return f"{value:.4g} ± {err:.2g}"


def markdown(table: dict) -> str:
    cols = SPONTANEOUS + FORCED
    head = ["phi", "kn", "dt_fraction", *cols, "fails (vs reference)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (phi, kn, dt) in sorted(table):
        row = table[(phi, kn, dt)]
        same_kn = [k for k in table if k[0] == phi and k[1] == kn]
        same_dt = [k for k in table if k[0] == phi and k[2] == dt]
        refs = []
        if len(same_kn) > 1:
            refs.append(min(same_kn, key=lambda k: k[2]))   # finest time step
        if len(same_dt) > 1:
            refs.append(max(same_dt, key=lambda k: k[1]))   # stiffest grains
        verdict = []
        for ref in refs:
            if ref == (phi, kn, dt):
                verdict.append("reference")
                continue
            if set(cols) <= set(row) and set(cols) <= set(table[ref]):
                bad = failures(row, table[ref])
                name = f"dt {ref[2]:g}" if ref[1] == kn else f"kn {ref[1]:g}"
                verdict.append(f"{name}: " + (", ".join(bad) if bad else "ok"))
        cells = [f"{phi:g}", f"{kn:g}", f"{dt:g}"]
        cells += [fmt(*row[c]) if c in row else "—" for c in cols]
        lines.append("| " + " | ".join(cells + ["; ".join(verdict)]) + " |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", type=Path, help="results folder of the convergence study")
    args = parser.parse_args()
    print(markdown(collect(args.results)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
