"""Figures drawn from synthetic datasets: the files exist, are images, and carry metadata.
(These check the drawing, not results: the datasets come from tests/synthetic_runs.py.)"""

from __future__ import annotations

import importlib
import json

import pytest
import synthetic_runs as syn
from PIL import Image

MIN_BYTES = 5_000


@pytest.mark.parametrize("number", [1, 2, 3])
def test_figure_files(tmp_path, number):
    datasets, _ = syn.cached_datasets()
    module = importlib.import_module(f"granwaves.figures.fig{number}")
    pdf, png = tmp_path / f"fig{number}.pdf", tmp_path / f"fig{number}.png"
    module.draw(datasets, pdf=str(pdf), png=str(png), dpi=60, phi=0.78)
    assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > MIN_BYTES
    with Image.open(png) as img:
        assert img.size[0] > 300 and img.size[1] > 200
        meta = img.info
    assert meta["Title"] == f"granwaves Fig. {number}"
    params = json.loads(meta["Subject"])
    assert all("git_commit" in attrs for attrs in params.values())


def test_fig3_refuses_a_phi_without_runs(tmp_path):
    from granwaves.figures import fig3

    with pytest.raises(ValueError, match="fig3 phi"):
        fig3.draw(syn.cached_datasets()[0], pdf=str(tmp_path / "a.pdf"),
                  png=str(tmp_path / "a.png"), phi=0.5)
