"""continuum.nc: the model evaluated at each run's own state (synthetic datasets)."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn


@pytest.fixture(scope="module")
def datasets():
    return syn.cached_datasets()[0]


def test_two_runs_at_different_bulk_phi_get_two_different_predictions(datasets):
    """Each run is compared with the model at its own measured phi_bulk and bulk shear rate:
    runs at different phi_bulk get different predictions, and one equals predict_run at
    that run's state."""
    from granwaves.continuum.per_run import predict_run
    from granwaves.datasets.rheology_fit import rheology_of

    sp, co = datasets["spontaneous"], datasets["continuum"]
    phi = sp["phi_bulk"].values
    i, j = int(np.argmin(phi)), int(np.argmax(phi))
    model = co["model_omega0"].values
    assert phi[i] < phi[j] and model[i] != pytest.approx(model[j], rel=0.05)
    run = sp.isel(run=i)
    law = rheology_of(datasets["rheology"], g=float(co.attrs["model_g"]))
    rate = float(run["shear_rate_bulk"])
    direct = predict_run(law, float(run["gap_height"]), float(run["phi_bulk"]),
                         float(run["phi_bulk_stderr"]), rate)
    assert model[i] == pytest.approx(direct.value["omega0_oscillator"] / rate, rel=1e-9)
    assert co["model_quality"].values[i] == pytest.approx(direct.value["quality_oscillator"],
                                                          rel=1e-9)


def test_the_model_is_pooled_over_a_condition_replicas(datasets):
    """The replicated condition (phi 0.76, three seeds) has one pooled prediction, the
    replicas' mean where their states agree."""
    sp, co = datasets["spontaneous"], datasets["continuum"]
    c = sp["condition"].values.tolist().index("phi~0.76")
    runs = sp["run_condition"].values == "phi~0.76"
    assert runs.sum() == 3
    assert co["model_omega0_pooled"].values[c] == pytest.approx(
        co["model_omega0"].values[runs].mean(), rel=1e-6)
