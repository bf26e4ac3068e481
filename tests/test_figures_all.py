"""Figure refusals. The three figures themselves are drawn through the workflow's own
command lines from synthetic datasets, and checked there (files, images, metadata):
tests/test_workflow_snakemake.py::test_every_workflow_command_runs_through_the_real_cli."""

from __future__ import annotations

import pytest
import synthetic_runs as syn


def test_fig3_refuses_a_phi_without_runs(tmp_path):
    from granwaves.figures import fig3

    with pytest.raises(ValueError, match="fig3 phi"):
        fig3.draw(syn.cached_datasets()[0], pdf=str(tmp_path / "a.pdf"),
                  png=str(tmp_path / "a.png"), phi=0.5)
