"""A run started from another run's final state (RunConfig.start_from, engine/restart.py):
the same grains, walls and cell, the flow carried on, bad files refused by name."""

import numpy as np
import pytest

from granwaves.config import RunConfig
from granwaves.engine.run import initial_state, simulate
from granwaves.engine.schedule import make_schedule
from granwaves.errors import ConfigError
from granwaves.io import write_netcdf

SPONTANEOUS = {"n_grains": 300, "gap_height": 16.0, "kn": 1.0e5, "growth_strain": 1.0,
               "transient_strain": 6.0, "record_strain": 3.0, "samples_per_strain": 25.0,
               "checkpoint_every_strain": 0.0, "seed": 3, "phi": 0.78, "dt_fraction": 0.08}
# A started run's bulk phi and pressure against those of the run it started from, over
# 3-strain records of 300 grains (each ~0.003 and ~15 % from its record's noise).
PHI_TOL = 0.006
PRESSURE_REL_TOL = 0.35


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("restart") / "run.nc"
    ds = simulate(RunConfig.from_dict(SPONTANEOUS), progress=None)
    write_netcdf(ds, path)
    return path, ds


def _started(path, ds, **over) -> RunConfig:
    return RunConfig.from_dict({**SPONTANEOUS, "start_from": str(path),
                                "cell_length": float(ds.attrs["cell_length"]),
                                "transient_strain": 1.0, **over})


def test_the_started_state_is_the_final_state_of_the_run_file(reference):
    path, ds = reference
    cfg = _started(path, ds)
    state = initial_state(cfg, make_schedule(cfg))
    assert state.meta["phase"] == "transient"  # no packing, no growth
    n = cfg.n_grains
    order = np.lexsort((state.grains.pos[:n, 1], state.grains.pos[:n, 0]))
    snap = np.lexsort((ds["grain_z"].values, ds["grain_x"].values))
    np.testing.assert_array_equal(state.grains.pos[:n, 0][order], ds["grain_x"].values[snap])
    np.testing.assert_array_equal(state.grains.diameter[order],
                                  ds["grain_diameter"].values[snap])
    # the walls where the snapshot has them (its wall_x is one step behind the final shift)
    one_step = 0.5 * cfg.wall_velocity * cfg.time_step
    assert abs(state.counters.shift_bottom - ds.attrs["wall_shift_bottom"]) < 1.5 * one_step
    np.testing.assert_array_equal(state.grains.pos[n:, 0], ds["wall_x"].values)
    # velocities on the nominal shear profile: the walls' speeds at the walls
    vx, z = state.grains.vel[:, 0], state.grains.pos[:n, 1]
    np.testing.assert_allclose(vx, cfg.shear_rate * (z - 0.5 * cfg.gap_height))


def test_a_forced_run_carries_on_the_steady_flow_of_its_reference(reference):
    path, ds = reference
    tone = {"direction": "z", "amplitude": 0.02 * ds.attrs["pressure"],
            "angular_frequency": 2.0}
    run = simulate(_started(path, ds, forcing=[tone], seed=4), progress=None)
    assert run.attrs["start_from"] == str(path)
    # the flow started steady: the same bulk phi and P after one strain of transient
    assert abs(run.attrs["phi_bulk"] - ds.attrs["phi_bulk"]) < PHI_TOL
    assert run.attrs["pressure"] == pytest.approx(ds.attrs["pressure"], rel=PRESSURE_REL_TOL)
    assert run.attrs["cell_length"] == ds.attrs["cell_length"]
    assert run.attrs["preparation_strain"] == 0  # no growth
    assert run.attrs["record_start_time"] == pytest.approx(1.0, rel=1e-3)  # the transient


@pytest.mark.parametrize("over, words", [
    ({"n_grains": 301}, "holds 300 grains; allowed: n_grains = 301"),
    ({"gap_height": 17.0}, "gap_height"),
    ({"cell_length": 50.0}, "cell_length"),
    ({"cell_length": None}, "without cell_length"),
])
def test_another_cell_is_refused_by_name(reference, over, words):
    path, ds = reference
    cfg = _started(path, ds, **over)
    with pytest.raises(ConfigError, match="start_from") as err:
        initial_state(cfg, make_schedule(cfg))
    assert words in str(err.value)


def test_a_missing_or_foreign_file_is_refused_by_name(reference, tmp_path):
    path, ds = reference
    for bad, words in ((tmp_path / "none.nc", "is not a file"),
                       (tmp_path / "text.nc", "is not a granwaves run file")):
        if words.endswith("run file"):
            bad.write_text("not a run file")
        cfg = _started(bad, ds)
        with pytest.raises(ConfigError, match=words):
            initial_state(cfg, make_schedule(cfg))
