"""Figure refusals and what a reader sees: physics labels in the legends, every model curve
visible. The three figures are also drawn through the workflow's own command lines from
synthetic datasets, and checked there (files, images, metadata):
tests/test_workflow_snakemake.py::test_every_workflow_command_runs_through_the_real_cli."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import synthetic_runs as syn


def _drawn(monkeypatch, number: int, datasets: dict, **kw):
    """The matplotlib Figure that fig<number>.draw would save."""
    module = importlib.import_module(f"granwaves.figures.fig{number}")
    captured = {}
    monkeypatch.setattr(module, "save", lambda fig, *a, **k: captured.setdefault("fig", fig))
    module.draw(datasets, pdf="unused.pdf", png="unused.png", **kw)
    return captured["fig"]


def test_fig3_refuses_a_phi_without_runs(tmp_path):
    from granwaves.figures import fig3

    with pytest.raises(ValueError, match="fig3 phi"):
        fig3.draw(syn.cached_datasets()[0], pdf=str(tmp_path / "a.pdf"),
                  png=str(tmp_path / "a.png"), phi=0.5)


@pytest.mark.parametrize("number", [1, 2, 3])
def test_no_legend_holds_a_path_token(monkeypatch, number):
    """Legends name physics (e = 0.2, kappa_n = ..., F = 0.1 P/d), never a run path's
    'key~value' tokens; the synthetic study has variants in e and forcing amplitude."""
    fig = _drawn(monkeypatch, number, syn.cached_datasets()[0])
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert texts and not [t for t in texts if "~" in t]
    if number == 3:
        assert any("F = 0.1 P/d" in t for t in texts)
        assert any(t.startswith("DEM, reference") for t in texts)


def test_fig3_keeps_the_g0_curve_visible_under_a_fitted_g_of_zero(monkeypatch):
    """A fitted g of 0 draws the same curve as the configured g = 0: the two lines differ in
    style (width), so neither hides the other."""
    data = dict(syn.cached_datasets()[0])
    co = data["continuum"].copy(deep=True)
    labels = co["g"].values.tolist()
    zero, fitted = labels.index("0"), labels.index("fitted")
    amp = co["amplitude"].values
    amp[:, fitted] = amp[:, zero]
    co["g_fitted"].values[:] = 0.0
    data["continuum"] = co
    fig = _drawn(monkeypatch, 3, data, phi=0.78)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    g0 = lines["model, g = 0"]
    fit = next(ln for name, ln in lines.items() if name.startswith("model, fitted g = 0"))
    np.testing.assert_allclose(g0.get_ydata(), fit.get_ydata())
    assert fit.get_linewidth() >= 3 * g0.get_linewidth() and fit.get_zorder() < g0.get_zorder()


@pytest.mark.parametrize("with_base_state", [True, False])
def test_fig4_draws_the_base_state_model_where_the_dataset_holds_it(monkeypatch,
                                                                    with_base_state):
    """The synthetic study's dispersion.nc holds the base-state model and a g fitted per phi:
    Fig. 4 names both in its legend; without the base-state variables it draws the rest."""
    data = dict(syn.cached_datasets()[0])
    ds = data["dispersion"]
    assert "condition_base_state_omega0" in ds and np.isnan(ds["g_value"].values[-1])
    if not with_base_state:
        data["dispersion"] = ds.drop_vars([v for v in ds.variables if "base_state" in str(v)])
    fig = _drawn(monkeypatch, 4, data)
    texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    base = [t for t in texts if t.startswith("model, measured base state")]
    assert any("fitted g at each condition's phi" in t for t in texts)
    assert len(base) == (2 if with_base_state else 0), texts
    markers = {ln.get_marker() for ax in fig.axes[:2] for ln in ax.get_lines()}
    assert ("D" in markers) == with_base_state


def test_redrawing_gives_the_same_bytes(tmp_path):
    """The same datasets redraw byte-identical files (no drawing time or commit inside), so
    that `make figures` leaves the published figures unmodified in git."""
    import time

    from granwaves.figures import fig3

    data = syn.cached_datasets()[0]
    for name in ("a", "b"):
        fig3.draw(data, pdf=str(tmp_path / f"{name}.pdf"), png=str(tmp_path / f"{name}.png"),
                  dpi=40, phi=0.78)
        time.sleep(1.1)  # a creation date in seconds would differ
    for ext in ("pdf", "png"):
        assert (tmp_path / f"a.{ext}").read_bytes() == (tmp_path / f"b.{ext}").read_bytes()
