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
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + fig.legends
    texts = [t.get_text() for legend in legends for t in legend.get_texts()]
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
def test_fig4_draws_one_model_reading_per_panel(monkeypatch, with_base_state):
    """Each panel of Fig. 4 holds one model reading, named in its title: the uniform model
    at the first g, then the measured base state where dispersion.nc holds it (else the
    uniform model at the fitted g), and that reading again at two gaps; one model line per
    condition drawn."""
    data = dict(syn.cached_datasets()[0])
    ds = data["dispersion"]
    assert "condition_base_state_omega0" in ds and np.isnan(ds["g_value"].values[-1])
    if not with_base_state:
        data["dispersion"] = ds.drop_vars([v for v in ds.variables if "base_state" in str(v)])
    fig = _drawn(monkeypatch, 4, data)
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 6 and all(t.count("model: ") == 1 for t in titles)
    assert "uniform state, forced resonance, g = 2" in titles[0]
    second = "measured base state" if with_base_state else "g fitted at each condition's phi"
    assert second in titles[2] and second in titles[4]
    points = [c for c in fig.axes[0].containers]  # one errorbar per condition
    models = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "-"
              and ln.get_marker() in ("None", "")]
    assert len(models) == len(points) > 1


def test_fig4_marks_a_condition_whose_replica_is_not_stationary(monkeypatch):
    """A replica whose record failed the stationarity check (spontaneous.nc) is said in the
    legend entry of its condition; a condition with no stationary replica is drawn open."""
    data = dict(syn.cached_datasets()[0])
    sp = data["spontaneous"].copy(deep=True)
    conditions = sp["run_condition"].values
    replicated = next(c for c in conditions if list(conditions).count(c) > 1)
    first = list(conditions).index(replicated)
    sp["stationarity_passed"].values[first] = 0
    data["spontaneous"] = sp
    fig = _drawn(monkeypatch, 4, data)
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    n = list(conditions).count(replicated)
    assert any(f"({n - 1} of {n} stationary)" in t for t in texts), texts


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


def test_fig5_draws_the_bulk_modes_the_model_and_the_wall_cell(monkeypatch):
    """Fig. 5 from the synthetic bulk.nc and dispersion.nc: every bulk condition's modes with
    its model curve, the wall cell's modes beside them, and the exponent's fit and chi^2/dof
    in the title of (c)."""
    data = syn.cached_datasets()[0]
    fig = _drawn(monkeypatch, 5, {"bulk": data["bulk"], "dispersion": data["dispersion"]})
    bulk = data["bulk"]
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    n_cond = bulk.sizes["condition"]
    assert sum(label.startswith("model, g = 2") for label in labels) == n_cond
    texts = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert sum(t.startswith("bulk") for t in texts) == n_cond
    assert any(t.startswith("walls") for t in texts)
    assert not [t for t in texts if "~" in t]
    title = fig.axes[2].get_title()
    assert "bulk exponent" in title and "chi^2" in title and "no fit" not in title
