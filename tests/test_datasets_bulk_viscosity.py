"""g.nc (datasets.bulk_viscosity): Lees-Edwards forced points are fitted on the periodic model
in the study's units, the damping of modes made by the model gives back its g, a wall-cell
condition without a carried base state is reported, not guessed, and the dataset holds
exactly its contract."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from granwaves.continuum import periodic
from granwaves.continuum.g_bulk import bulk_state, model_quality
from granwaves.continuum.rheology_law import Rheology
from granwaves.contract.catalogue import DATASETS
from granwaves.contract.check import check
from granwaves.datasets.bulk_viscosity import reduce_g
from granwaves.points import condition_path
from granwaves.response import response_from_complex_amplitude

LAW = Rheology(phi_c=0.8170038, a=0.4171196, b=0.3352903, mu_c=0.2844087, delta_mu=0.6275113)
RATIOS = (0.55, 1.09, 1.83, 0.84, 1.35, 2.35)
G_TRUE, RATE, LENGTH_Z, PHI = 1.5, 0.5, 80.0, 0.78


def _rheology() -> xr.Dataset:
    return xr.Dataset({k: ((), getattr(LAW, k)) for k in ("phi_c", "a", "b", "mu_c",
                                                            "delta_mu")})


def _forced(cell: str, rng) -> xr.Dataset:
    """Two runs of three tones each, made by the periodic model at g = G_TRUE (5 % and 0.05
    rad errors), in code units with the bulk shear rate RATE."""
    k = 2 * math.pi / LENGTH_Z
    law = LAW.replace(g=G_TRUE)
    omega0 = float(periodic.periodic_modes(law, PHI, k).omega0)
    omega = np.array(RATIOS) * omega0
    amp, phase = response_from_complex_amplitude(periodic.periodic_chi(law, PHI, k, omega)[1],
                                                 1.0)
    amp = amp * np.exp(rng.normal(0, 0.05, amp.size))
    phase = phase + rng.normal(0, 0.05, amp.size)
    points = [{"cell": cell, "gap_height": LENGTH_Z, "phi": PHI, "seed": s,
               "omega_ratio": "+".join(f"{r:g}" for r in RATIOS[3 * (s - 1):3 * s])}
              for s in (1, 1, 1, 2, 2, 2)]
    coords = {"run": ("point", [f"run{p['seed']}" for p in points]),
              "swept_values": ("point", [json.dumps(p, sort_keys=True) for p in points]),
              "param_cell": ("point", [cell] * 6), "param_gap_height": ("point", [LENGTH_Z] * 6),
              "param_phi": ("point", [PHI] * 6)}
    return xr.Dataset({"omega_code": ("point", omega * RATE),
                       "chi_amplitude_z": ("point", amp / RATE),
                       "chi_amplitude_z_stderr": ("point", 0.05 * amp / RATE),
                       "phase_z": ("point", phase), "phase_z_stderr": ("point", np.full(6, .05)),
                       "phi_bulk": ("point", np.full(6, PHI)),
                       "shear_rate_bulk": ("point", np.full(6, RATE)),
                       "pressure": ("point", np.full(6, LAW.f(PHI) * RATE**2)),
                       "lockin_blocks": ("point", np.full(6, 16))}, coords=coords)


def _dispersion() -> xr.Dataset:
    return xr.Dataset(coords={"g": ["2", "0"], "condition": ["other"]})


def test_lees_edwards_points_give_g_on_the_periodic_model():
    ds = reduce_g(_forced("lees_edwards", np.random.default_rng(5)), _rheology(),
                  _dispersion())
    assert check(ds, DATASETS["g"]) == []
    assert ds.sizes["condition"] == 0 and ds.sizes["bulk_condition"] == 1
    row = ds.isel(bulk_condition=0)
    assert float(row["bulk_length_z"]) == LENGTH_Z and int(row["bulk_n_tones"]) == 6
    assert float(row["bulk_pressure"]) == pytest.approx(LAW.f(PHI))
    assert float(row["g_bulk_95_low"]) < G_TRUE < float(row["g_bulk_95_high"])
    assert float(row["g_bulk"]) == pytest.approx(G_TRUE, abs=0.3)
    assert float(row["g_bulk_chi2_per_dof"]) < 3
    assert float(row["g_bulk_frequency_scale"]) == pytest.approx(1.0, abs=0.05)


def test_a_wall_condition_without_its_carried_base_state_says_so():
    ds = reduce_g(_forced("walls", np.random.default_rng(6)), _rheology(), _dispersion())
    assert check(ds, DATASETS["g"]) == []
    assert ds.sizes["condition"] == 1 and ds.sizes["bulk_condition"] == 0
    assert np.isnan(float(ds["g_wall"][0]))
    assert "not in dispersion.nc" in str(ds["g_wall_message"].values[0])
    assert "not in dispersion.nc" in str(ds["g_uniform_message"].values[0])


def _bulk(quality_of) -> xr.Dataset:
    """bulk.nc's fields that g.nc reads, for one Lees-Edwards condition at PHI, L_z =
    LENGTH_Z (the forced runs' condition): its measured state a few % off the law's, the
    pooled Q of u_hat_z of modes 1-3 = quality_of(state, k) (5 % errors, 14 dof), mode 4 not
    measured."""
    name = condition_path({"cell": "lees_edwards", "gap_height": LENGTH_Z, "phi": PHI})
    pressure, mu = 0.97 * LAW.f(PHI), 1.01 * LAW.mu(PHI)
    state = bulk_state(LAW, PHI, pressure, mu)
    k = periodic.cell_wavenumbers(LENGTH_Z, 4)
    quality = np.full((1, 4, 2), np.nan)
    quality[0, :3, 1] = quality_of(state, k[:3])
    cm = ("condition", "mode", "component")
    return xr.Dataset(
        {"condition_phi_bulk": ("condition", [PHI]),
         "condition_gap_height": ("condition", [LENGTH_Z]),
         "condition_n_pooled": ("condition", [3]),
         "pooled_pressure_scaled": ("condition", [pressure]), "pooled_mu": ("condition", [mu]),
         "pooled_quality": (cm, quality), "pooled_quality_stderr": (cm, 0.05 * quality),
         "pooled_quality_dof": (cm, np.where(np.isfinite(quality), 14.0, np.nan))},
        coords={"condition": [name], "mode": [1, 2, 3, 4], "component": ["x", "z"]})


def test_the_damping_of_model_made_modes_gives_back_their_g():
    """Q_1..3 made by the model's oscillator reading at g = G_TRUE at the condition's measured
    state (not the law's): g_damping is G_TRUE, the modes and dof are those fitted, and the
    condition is the forced one's reference."""
    ds = reduce_g(_forced("lees_edwards", np.random.default_rng(7)), _rheology(),
                  _dispersion(), bulk=_bulk(lambda state, k: model_quality(
                      state, k, [G_TRUE], "oscillator")[0]))
    assert check(ds, DATASETS["g"]) == []
    row = ds.isel(bulk_spontaneous_condition=0)
    assert str(ds["bulk_reference_condition"].values[0]) == str(
        row["bulk_spontaneous_condition"].values)
    assert float(row["bulk_spontaneous_pressure"]) == pytest.approx(0.97 * LAW.f(PHI))
    assert float(row["g_damping"]) == pytest.approx(G_TRUE, abs=2e-3)
    assert float(row["g_damping_95_low"]) < G_TRUE < float(row["g_damping_95_high"])
    assert float(row["g_damping_chi2_per_dof"]) < 1e-4
    assert str(row["g_damping_modes"].values) == "1, 2, 3"
    assert float(row["g_damping_dof"]) == 2
    assert float(row["g_damping_interval_dof"]) == pytest.approx(14.0)
    # the free-mode reading of the same Q is another estimator: it fits, elsewhere
    assert np.isfinite(float(row["g_damping_free"]))
    assert abs(float(row["g_damping_free"]) - G_TRUE) > 1e-2


def test_a_condition_without_a_measured_mode_says_so():
    ds = reduce_g(_forced("lees_edwards", np.random.default_rng(8)), _rheology(),
                  _dispersion(), bulk=_bulk(lambda state, k: np.full(k.size, np.nan)))
    assert check(ds, DATASETS["g"]) == []
    assert np.isnan(float(ds["g_damping"][0]))
    message = str(ds["g_damping_message"].values[0])
    assert message.startswith("no fit") and "quality" in message
