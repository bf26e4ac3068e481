"""comparison.md's matched-state sections (datasets.compare_matched, datasets.matched,
datasets.power_law) on hand-built datasets with a known slope, offset, ratio and power law:
the runs of each condition at their own phi_bulk, the forced series' resonance and peak."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from granwaves.datasets.cf import swept_json
from granwaves.datasets.compare_matched import (
    COINCIDES,
    INSENSITIVE,
    PREDICTED,
    MatchedState,
    comparison_rows,
    kn_rows,
    matched_sections,
)
from granwaves.datasets.matched import neighbours, selected_runs
from granwaves.datasets.power_law import power_law_rows
from granwaves.points import condition_path

PHI_C, EXPONENT, PREFACTOR = 0.817, -1.5, 0.0165
#: The variant e = 0.9 is this much below the reference at the same phi_bulk.
E09_RATIO = 0.87
#: Seeds per condition; the reference's phi_bulk lands this far below the variants'.
SEEDS = (1, 2, 3, 4, 5, 6)
REF_OFFSET = -0.0012


def _omega(phi):
    return PREFACTOR * (PHI_C - phi) ** EXPONENT


def _spontaneous(rng, unstationary=("phi~0.77/seed~2",)) -> xr.Dataset:
    """A phi scan 0.74-0.80 (a power law with phi_c 0.817, exponent -3/2; Q falls as
    1.55 exp(-19 (phi - 0.78))), the reference at 0.78 landing 0.0012 low, e = 0.9 at 13 %
    below the law, kn x 5 on it; 1 % scatter; one run not stationary."""
    points, groups, phi, omega, quality, kn = [], [], [], [], [], []
    conditions = [({"phi": p}, "phi_scan", 1.0, 0.0) for p in (0.74, 0.76, 0.77, 0.79, 0.80)]
    conditions += [({"phi": 0.78}, "phi_scan", 1.0, REF_OFFSET),
                   ({"phi": 0.78, "restitution": 0.9}, "variants", E09_RATIO, 0.0),
                   ({"phi": 0.78, "kn": 5e5}, "variants", 1.0, 0.0),
                   ({"phi": 0.78, "kn": 2.5e6}, "kappa_n", 1.0, 0.0)]
    for cond, group, ratio, offset in conditions:
        for seed in SEEDS:
            points.append({**cond, "seed": seed})
            groups.append(group)
            x = cond["phi"] + offset + rng.normal(0, 2e-4)
            phi.append(x)
            omega.append(ratio * _omega(x) * math.exp(rng.normal(0, 0.01)))
            quality.append(1.55 * math.exp(-19 * (x - 0.78) + rng.normal(0, 0.01)))
            kn.append(cond.get("kn", 1e5))
    paths = [condition_path(p) + f"/seed~{p['seed']}" for p in points]
    run_cond = [condition_path(p) for p in points]
    conds = list(dict.fromkeys(run_cond))
    omega, quality = np.array(omega), np.array(quality)
    stationary = np.array([p not in unstationary for p in paths], int)
    n = len(points)
    return xr.Dataset(
        {"phi_bulk": ("run", np.array(phi)), "phi_bulk_stderr": ("run", np.full(n, 2e-4)),
         "omega0_over_shear_rate": ("run", omega),
         "omega0_over_shear_rate_stderr": ("run", 0.01 * omega),
         "quality_oscillator": ("run", quality),
         "quality_oscillator_stderr": ("run", 0.01 * quality),
         "spectrum_error_dof": ("run", np.full(n, 7.0)), "kn": ("run", np.array(kn)),
         "stationarity_passed": ("run", stationary),
         "condition_stationary": ("condition", np.ones(len(conds), int))},
        coords={"run": ("run", paths), "run_condition": ("run", run_cond),
                "swept_values": ("run", swept_json(points)),
                "condition": ("condition", conds),
                "condition_group": ("condition", [groups[run_cond.index(c)] for c in conds]),
                "condition_swept_values": ("condition", [json.dumps(
                    {k: v for k, v in points[run_cond.index(c)].items() if k != "seed"})
                    for c in conds])})


def _forced(rng, peak_ratio=0.76) -> xr.Dataset:
    """Forced series (driven oscillators, Q 1.5) of the reference at phi 0.78 (3 replicas)
    and of kn x 5 (1 replica), its peak `peak_ratio` of the reference's, every tone
    around omega_0 of its condition's law at its phi_bulk; and one series at 0.76, 0.80
    for the peak's slope (peak ~ (phi_c - phi)^1.5)."""
    ratios = np.array([0.4, 0.55, 0.7, 0.84, 0.97, 1.09, 1.21, 1.35, 1.61, 1.83, 2.07, 2.35])
    rows = {k: [] for k in ("omega_over_shear_rate", "phase_z", "phase_z_stderr",
                            "response_z", "response_z_stderr", "phi_bulk", "lockin_blocks")}
    points = []
    series = [({"phi": 0.78}, s, 1.0) for s in (1, 2, 3)] + [({"phi": 0.78, "kn": 5e5}, 1,
                                                               peak_ratio)]
    series += [({"phi": 0.76, "kn": 5e4}, 1, 1.0), ({"phi": 0.80, "kn": 6e5}, 1, 1.0)]
    for cond, seed, ratio in series:
        x = cond["phi"] + rng.normal(0, 2e-4)
        w0 = _omega(x)
        omega = w0 * ratios
        gamma = w0 / 1.5
        peak = ratio * 100 * (PHI_C - x) ** 1.5
        amp = peak * gamma * omega / np.sqrt((w0**2 - omega**2) ** 2 + (gamma * omega) ** 2)
        rows["omega_over_shear_rate"] += list(omega)
        rows["phase_z"] += list(np.arctan2(w0**2 - omega**2, gamma * omega)
                                + rng.normal(0, 0.01, omega.size))
        rows["phase_z_stderr"] += [0.01] * omega.size
        rows["response_z"] += list(amp * (1 + rng.normal(0, 0.01, omega.size)))
        rows["response_z_stderr"] += list(0.01 * amp)
        rows["phi_bulk"] += [x] * omega.size
        rows["lockin_blocks"] += [16] * omega.size
        points += [{**cond, "seed": seed, "omega_ratio": float(r)} for r in ratios]
    return xr.Dataset({k: ("point", np.array(v)) for k, v in rows.items()},
                      coords={"swept_values": ("point", swept_json(points))})


@pytest.fixture(scope="module")
def state():
    rng = np.random.default_rng(11)
    return MatchedState(_spontaneous(rng), _forced(rng), None, "phi_scan", "phi~0.78")


def test_the_local_slope_is_the_laws_at_the_reference_phi(state):
    slope, conds, _ = state.slope("omega_0", 0.78)
    # d ln omega / d phi = -x / (phi_c - phi) = 40.5 at 0.78 (the chord 0.77-0.79: 41)
    assert slope.slope == pytest.approx(1.5 / (PHI_C - 0.78), rel=0.05)
    assert conds == ["phi~0.77", "phi~0.78", "phi~0.79"]
    assert slope.n_points == 3 * len(SEEDS) - 1      # the non-stationary run left out


def test_the_variants_are_compared_at_matched_phi(state):
    """e = 0.9 is 13 % below the reference at the same phi, but the reference sits 0.0012
    lower: as measured -8 %, matched -13 % within its error; kn x 5 is on the law: matched
    1 (p large) although it reads +5 % as measured."""
    e09 = state.compare("omega_0", "phi~0.78/restitution~0.9", "phi~0.78")
    assert e09.raw_ratio == pytest.approx(E09_RATIO * math.exp(40.5 * 0.0012), rel=0.02)
    assert e09.ratio == pytest.approx(E09_RATIO, abs=3 * e09.log_stderr)
    assert e09.p_value < 0.01
    kn5 = state.compare("omega_0", "kn~500000/phi~0.78", "phi~0.78")
    assert kn5.raw_ratio > 1.03 and kn5.ratio == pytest.approx(1.0, abs=3 * kn5.log_stderr)
    assert kn5.correction == pytest.approx(-kn5.dx * 40.5, rel=0.1)


def test_the_forced_resonance_and_peak_at_matched_phi(state):
    """The forced series resonate at omega_0 of their state: forced / spontaneous is 1;
    the kn x 5 peak is 0.76 of the reference's at the same phi."""
    res = state.compare("resonance", "phi~0.78", "phi~0.78", "omega_0")
    assert res.ratio == pytest.approx(1.0, abs=max(3 * res.log_stderr, 0.02))
    peak = state.compare("peak", "kn~500000/phi~0.78", "phi~0.78")
    assert peak.ratio == pytest.approx(0.76, rel=0.03)
    assert peak.p_value < 0.01


def test_the_rows_hold_every_comparison_and_the_claims(state):
    rows, claims = comparison_rows(state)
    names = [r[0] for r in rows]
    assert "omega_0: phi = 0.78, e = 0.9 / phi = 0.78" in names
    assert any(n.startswith("forced peak") and "k_n = 5 x 10^5" in n for n in names)
    verdicts = {r[0]: r[2] for r in claims[INSENSITIVE]}
    assert verdicts["omega_0: phi = 0.78, e = 0.9 / phi = 0.78"].startswith("rejected")
    assert verdicts["omega_0: phi = 0.78, k_n = 5 x 10^5 / phi = 0.78"] == \
        "not rejected at p < 0.01"
    assert claims[COINCIDES]


def test_the_kn_table_has_one_column_per_stiffness(state):
    """x 1, x 5 and x 25 (a condition outside the variants group: it differs from the
    reference only by kn), softest first."""
    header, rows = kn_rows(state)
    assert [h.split(" (")[0] for h in header[1:]] == ["kappa_n x 1", "kappa_n x 5",
                                                      "kappa_n x 25"]
    assert [r[0] for r in rows][:2] == ["omega_0", "Q"]
    assert "ratio" in rows[0][2] and "p = " in rows[0][2]
    assert rows[0][3].startswith("2.3") and "ratio 1.0" in rows[0][3]
    # x 25 has no forced series: said so, not left blank
    assert rows[-1][3] == "not measured"


def test_dem_against_the_model_at_each_runs_state():
    """A model 25 % above every run (continuum.nc per run): the ratio is 0.8 with no
    correction (the same runs), and the claim is rejected."""
    rng = np.random.default_rng(16)
    sp = _spontaneous(rng)
    omega = sp["omega0_over_shear_rate"].values
    continuum = xr.Dataset({"model_omega0": ("run", omega / 0.8),
                            "model_omega0_stderr": ("run", 0.005 * omega)},
                           attrs={"model_g": 2.0})
    state = MatchedState(sp, _forced(rng), None, "phi_scan", "phi~0.78", continuum)
    m = state.compare("omega_0", "phi~0.78", "phi~0.78", "model omega_0")
    assert m.ratio == pytest.approx(0.8, rel=1e-6) and m.correction == 0.0
    _, claims = comparison_rows(state)
    (row,) = [r for r in claims[PREDICTED] if r[0].endswith(": phi = 0.78")]
    assert row[2] == "rejected at p < 0.01"


def test_the_sections_render_without_dispersion():
    rng = np.random.default_rng(12)
    sections = matched_sections(_spontaneous(rng), _forced(rng), None, "phi_scan", "phi~0.78")
    assert [len(s[2]) > 0 for s in sections] == [True] * 4


def test_the_power_law_on_individual_runs():
    """Runs on an exact power law (1 % scatter, 1 % errors): the fit with phi_c fixed finds
    -3/2 and fits; phi_c free finds it too; the local exponents are each -3/2."""
    rng = np.random.default_rng(13)
    sp = _spontaneous(rng)
    sp = sp.isel(run=[i for i, c in enumerate(sp["run_condition"].values)
                      if "/" not in str(c)], condition=slice(0, 6))
    rheology = xr.Dataset({"phi_c": PHI_C, "phi_c_stderr": 1e-4, "b": 0.33,
                           "b_stderr": 0.002})
    rows = power_law_rows(sp, rheology, "phi_scan")
    fixed, free, *local = rows
    assert float(fixed[1].split("x = ")[1].split(" +-")[0]) == pytest.approx(-1.5, abs=0.05)
    assert fixed[2] == "a power law over the range"
    assert "phi_c = 0.81" in free[1]
    assert len(local) == 5
    for row in local:
        assert float(row[1].split(" +-")[0]) == pytest.approx(-1.5, abs=0.25)


def test_a_bent_law_is_called_a_chord():
    """Runs whose exponent steepens from -1.1 to -1.7 across the scan: the fit with phi_c
    fixed fails its chi^2 and says it is a chord."""
    rng = np.random.default_rng(14)
    sp = _spontaneous(rng)
    sp = sp.isel(run=[i for i, c in enumerate(sp["run_condition"].values)
                      if "/" not in str(c)], condition=slice(0, 6))
    x = sp["phi_bulk"].values
    bent = PREFACTOR * (PHI_C - x) ** (-1.5 - 15 * (0.78 - x))
    sp["omega0_over_shear_rate"] = ("run", bent)
    sp["omega0_over_shear_rate_stderr"] = ("run", 0.005 * bent)
    rheology = xr.Dataset({"phi_c": PHI_C, "phi_c_stderr": 1e-4, "b": 0.33,
                           "b_stderr": 0.002})
    fixed = power_law_rows(sp, rheology, "phi_scan")[0]
    assert "a chord over phi_bulk" in fixed[2]


def test_the_one_replica_rule_selects_the_runs():
    sp = _spontaneous(np.random.default_rng(15))
    sel = selected_runs(sp)
    runs = sp["run"].values
    assert [str(runs[i]) for i in sel["phi~0.77"]] == [f"phi~0.77/seed~{s}" for s in SEEDS
                                                       if s != 2]
    assert neighbours({"a": 0.74, "b": 0.76, "c": 0.78, "d": 0.8}, 0.78) == ["b", "c", "d"]
    assert neighbours({"a": 0.74, "b": 0.76}, 0.74) == ["a", "b"]
