"""simulate(): the run file's contract (docs/run-file.md), bad input refused before any
stepping, and, marked slow, the bulk-phi targets and a steady sheared state of the paper's
cell (docs/engine.md)."""

import json

import numpy as np
import pytest
import yaml
from engine_states import EARLIER_NUMERICS

from granwaves.cli import main as cli_main
from granwaves.config import MAX_DT_FRACTION, RunConfig
from granwaves.contract.run_file import (
    LEES_EDWARDS_ONLY,
    RUN_ATTRIBUTES,
    RUN_COORDS,
    RUN_VARIABLES,
)
from granwaves.engine.output import bulk_shear_rate
from granwaves.engine.run import simulate

SMALL = {**EARLIER_NUMERICS, "n_grains": 300, "gap_height": 16.0, "kn": 1.0e5,
         "growth_strain": 1.0,
         "transient_strain": 4.0, "record_strain": 4.0, "samples_per_strain": 25.0,
         "checkpoint_every_strain": 0.0, "seed": 3,
         "forcing": [{"direction": "z", "amplitude": 0.5, "angular_frequency": 2.0}]}
STRESS_REL_TOL = 0.15  # bulk sigma_zz vs wall P, top vs bottom wall (short record)
# The dimensionless numbers by a second route (bulk stress for P, a two-slab slope for the
# shear rate, phi / mean grain area for the number density): the routes differ by the
# record's noise, about 1 % in this 4-strain record.
SECOND_ROUTE_REL_TOL = 0.05
NUMBER_DENSITY_REL_TOL = 0.03
PHI_TOL = 0.002  # required: measured bulk phi within 0.002 of its target
PROFILE_LINEAR_TOL = 0.10  # required: bulk profile linear within 10 %
MEAN_OVERLAP_MAX = 0.01  # required: mean overlap below 1 % of d

VARIABLES = [n for n in RUN_VARIABLES if n not in RUN_COORDS and n not in LEES_EDWARDS_ONLY]
ATTRIBUTES = list(RUN_ATTRIBUTES)


@pytest.fixture(scope="module")
def run():
    return simulate(RunConfig.from_dict(SMALL), progress=None)


def test_run_file_has_every_documented_name_with_units(run):
    for name in VARIABLES:
        assert name in run.variables, name
        assert run[name].attrs.get("units") and run[name].attrs.get("long_name"), name
    for name in ("time", "strain", "mode", "z"):
        assert run[name].attrs.get("units") and run[name].attrs.get("long_name"), name
    for name in ATTRIBUTES + list(RunConfig().to_dict()):
        assert name in run.attrs, name
    assert run["u_hat_z"].dims == ("mode", "time")
    assert run.sizes["mode"] == RunConfig().n_modes
    assert run.sizes["time"] == SMALL["record_strain"] * SMALL["samples_per_strain"]
    assert np.all(run["n_contacts"] > 0) and np.all(run["pressure"] > 0)  # every sample
    assert run["strain"][-1] == pytest.approx(SMALL["record_strain"], rel=1e-3)


def test_run_file_stresses_are_consistent(run):
    p = run.attrs["pressure"]
    assert p > 0 and 0 < run.attrs["mu"] < 1
    assert float(run["pressure_top"].mean()) == pytest.approx(
        float(run["pressure_bottom"].mean()), rel=STRESS_REL_TOL)
    assert -float(run["bulk_stress_zz"].mean()) == pytest.approx(p, rel=STRESS_REL_TOL)
    assert float(run["bulk_stress_xz"].mean()) == pytest.approx(run.attrs["shear_stress"],
                                                                rel=STRESS_REL_TOL)
    assert 0 < run.attrs["shear_rate_bulk"] < SMALL.get("shear_rate", 1.0) * 1.05


def test_dimensionless_numbers_follow_from_the_record(run):
    """kappa_n = kn / P, I = gamma_dot_bulk d sqrt(rho / P) and the forcing n f d / P
    (docs/engine.md, "Measurements"), each rebuilt from the run file's series by another
    route than the engine's: P from the bulk stress (which the wall stress balances), the
    bulk shear rate from the mean u_x of the two central quarters of the gap, the number
    density from the bulk phi and the mean grain area (rho = d = 1)."""
    gap = SMALL["gap_height"]
    p_bulk = -float(run["bulk_stress_zz"].mean())
    z, u = run["z"].values, run["u_x_profile"].values
    lower = (z >= 0.25 * gap) & (z < 0.5 * gap)
    upper = (z >= 0.5 * gap) & (z <= 0.75 * gap)
    rate = (u[upper].mean() - u[lower].mean()) / (z[upper].mean() - z[lower].mean())
    grain_area = np.mean(np.pi * run["grain_diameter"].values ** 2 / 4.0)
    density = run.attrs["phi_bulk"] / grain_area
    force_per_grain = SMALL["forcing"][0]["amplitude"]
    assert run.attrs["number_density"] == pytest.approx(density, rel=NUMBER_DENSITY_REL_TOL)
    assert run.attrs["kappa_n"] == pytest.approx(SMALL["kn"] / p_bulk,
                                                 rel=SECOND_ROUTE_REL_TOL)
    assert run.attrs["shear_rate_bulk"] == pytest.approx(rate, rel=SECOND_ROUTE_REL_TOL)
    assert run.attrs["inertial_number"] == pytest.approx(rate / np.sqrt(p_bulk),
                                                         rel=SECOND_ROUTE_REL_TOL)
    forcing, = json.loads(run.attrs["forcing_in_P_per_d"])
    assert forcing == pytest.approx(density * force_per_grain / p_bulk,
                                    rel=SECOND_ROUTE_REL_TOL)


def test_bulk_shear_rate_is_the_central_slope():
    z = np.linspace(0.5, 39.5, 40)
    u = 0.9 * (z - 20) + np.where(z < 10, -3.0, 0.0)  # slipping wall layer outside
    assert bulk_shear_rate(z, u, 40.0) == pytest.approx(0.9, rel=1e-12)


@pytest.mark.parametrize("override, key, allowed", [
    ("phi=0.95", "phi", "< 0.9"),
    ("phi=0.0", "phi", "> 0.0"),
    ("restitution=0.0", "restitution", ">= 0.001"),
    ("restitution=1.5", "restitution", "<= 1.0"),
    ("dt=0.01", "dt", f"dt <= {MAX_DT_FRACTION} t_c"),
    ("kn=-1.0", "kn", "> 0.0"),
    ("gap_height=6.0", "gap_height", ">= 5 * diameter_max"),
    ("restitutoin=0.5", "restitutoin", "did you mean 'restitution'"),
])
def test_bad_input_refused_before_any_stepping(tmp_path, capsys, monkeypatch, override, key,
                                               allowed):
    """Refused with a message naming the key, the value and what is allowed, before the
    state is built or the step loop runs (both replaced here by functions that fail)."""
    import granwaves.engine.advance
    import granwaves.engine.run

    def not_reached(*args, **kwargs):
        raise AssertionError("a refused config reached the state or the step loop")

    monkeypatch.setattr(granwaves.engine.run, "initial_state", not_reached)
    monkeypatch.setattr(granwaves.engine.advance, "run_chunk", not_reached)
    config = tmp_path / "run.yaml"
    config.write_text(yaml.safe_dump(SMALL))
    out = tmp_path / "run.nc"
    assert cli_main(["simulate", str(config), "-o", str(out), "--set", override]) == 2
    err = capsys.readouterr().err
    value = override.split("=")[1]
    assert f"{key}:" in err and value in err and allowed in err
    assert not out.exists() and not list(tmp_path.glob("*.npz"))


def test_api_refuses_an_unvalidated_config():
    import dataclasses

    bad = dataclasses.replace(RunConfig(), phi=1.2)  # bypasses from_dict
    with pytest.raises(ValueError, match="phi: 1.2 is out of range"):
        simulate(bad, progress=None)


def test_fixed_cell_length_is_kept():
    """cell_length set (forced runs: the reference's final L): no feedback on L."""
    cfg = RunConfig.from_dict({**SMALL, "cell_length": 22.6, "forcing": []})
    ds = simulate(cfg, progress=None)
    assert ds.attrs["cell_length"] == 22.6
    assert json.loads(ds.attrs["length_feedback"]) == []
    free = RunConfig.from_dict({**SMALL, "forcing": []})
    assert json.loads(simulate(free, progress=None).attrs["length_feedback"])  # fed back


@pytest.mark.slow
@pytest.mark.parametrize("phi, kn", [(0.76, 1.0e5), (0.78, 1.0e5), (0.80, 6.0e5)])
def test_bulk_phi_hits_its_target(phi, kn):
    """The paper's geometry (2000 grains, H = 40 d) at kappa_n ~ 1e3-4e3 for speed (kn = 1e5
    at 0.80 is kappa_n ~ 300: it blew up on an overlap of 0.1 d after 147 strain);
    the bulk phi of one 1-strain window scatters by ~0.0015 here, ~0.004 in a 20 d gap. The
    default transient; a record long enough to see the bulk keep compacting after a
    feedback made on a young flow (docs/engine.md: 0.7626 recorded for 0.76 that way)."""
    cfg = RunConfig.from_dict({**EARLIER_NUMERICS, "n_grains": 2000, "gap_height": 40.0,
                               "kn": kn, "phi": phi,
                               "record_strain": 80.0,
                               "checkpoint_every_strain": 0.0, "seed": 11})
    ds = simulate(cfg, progress=None)
    assert ds.attrs["phi_bulk"] == pytest.approx(phi, abs=PHI_TOL)
    assert ds.attrs["phi_target_missed"] == 0
    assert ds.attrs["phi_global"] < ds.attrs["phi_bulk"]  # wall layers are looser


@pytest.mark.slow
def test_missed_target_is_reported(caplog):
    cfg = RunConfig.from_dict({**EARLIER_NUMERICS, "n_grains": 300, "gap_height": 16.0,
                               "kn": 1.0e5, "phi": 0.78, "transient_strain": 0.0,
                               "record_strain": 2.0,
                               "phi_tolerance": 1e-4, "checkpoint_every_strain": 0.0})
    ds = simulate(cfg, progress=None)  # no transient, so no feedback on L: a miss
    assert ds.attrs["phi_target_missed"] == 1
    assert "PHI TARGET MISSED" in caplog.text


@pytest.mark.slow
def test_paper_cell_reaches_a_steady_state():
    """About 2000 grains, H = 40 d, phi = 0.78, e = 0.5, kn = 1e6 (kappa_n ~ 1e4), mu_p =
    0.4: after the transient P and tau are stationary, the bulk profile is linear, the
    overlaps small and I ~ 0.1 (a shorter run than docs/engine.md's reference)."""
    cfg = RunConfig.from_dict({**EARLIER_NUMERICS, "n_grains": 2000, "gap_height": 40.0,
                               "phi": 0.78, "restitution": 0.5, "kn": 1.0e6,
                               "record_strain": 25.0,
                               "checkpoint_every_strain": 0.0})
    ds = simulate(cfg, progress=None)
    a = ds.attrs
    assert a["stationary"] == 1, (a["pressure_drift"], a["pressure_drift_error"])
    z, u = ds["z"].values, ds["u_x_profile"].values
    central = (z >= 10.0) & (z <= 30.0)
    fit = np.polyval(np.polyfit(z[central], u[central], 1), z[central])
    span = abs(fit[-1] - fit[0])
    assert np.max(np.abs(u[central] - fit)) < PROFILE_LINEAR_TOL * span
    assert a["mean_overlap_record"] < MEAN_OVERLAP_MAX
    assert 0.05 < a["inertial_number"] < 0.2
    assert 3e3 < a["kappa_n"] < 3e4
    assert a["phi_bulk"] == pytest.approx(0.78, abs=PHI_TOL)


def test_forcing_off_during_growth_and_on_from_the_transient():
    """The bulk forcing would shake the loose growing packing: it starts with the transient.
    A growth with forcing differs from one without; here the grown states must coincide."""
    from granwaves.engine.run import prepared_state

    cfg = RunConfig.from_dict(SMALL)
    forced, _ = prepared_state(cfg, "transient")
    unforced, _ = prepared_state(cfg.replace(forcing=[]), "transient")
    np.testing.assert_array_equal(forced.grains.pos, unforced.grains.pos)
    np.testing.assert_array_equal(forced.tones.amplitude, [0.5])


def test_compiled_kernels_serve_a_real_run(tmp_path):
    """`granwaves workflow-compile` (the workflow runs it before the first runs) leaves every
    kernel a run needs in numba's cache: a forced run with a transient (the L feedback) and
    checkpoints, in a fresh interpreter, then compiles nothing new."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    subprocess.run([sys.executable, "-m", "granwaves", "workflow-compile"], env=env,
                   check=True, capture_output=True)

    def cache_files():
        return {p: p.stat().st_mtime_ns for p in (tmp_path / "cache").rglob("*")
                if p.is_file()}

    compiled = cache_files()
    assert any(p.suffix == ".nbc" for p in compiled)
    cfg = {**SMALL, "checkpoint_every_strain": 2.0}
    code = ("import json; from granwaves.config import RunConfig;"
            "from granwaves.engine.run import simulate;"
            f"simulate(RunConfig.from_dict(json.loads({json.dumps(json.dumps(cfg))})),"
            f" checkpoint={str(tmp_path / 'run.ckpt.npz')!r}, progress=None)")
    subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
    assert cache_files() == compiled
