"""signals.nc from a reference published without its run file (datasets/signals.py): the
reference's snapshot and trace carried over from the published signals.nc."""

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.contract.catalogue import DATASETS
from granwaves.contract.check import check
from granwaves.datasets.signals import REFERENCE_VARIABLES, carried_reference, reduce_signals
from granwaves.errors import DatasetError


def test_a_carried_reference_gives_the_published_signals_again():
    datasets, _ = syn.cached_datasets()
    published, spontaneous = datasets["signals"], datasets["spontaneous"]
    path = published.attrs["reference_run"]
    again = reduce_signals(carried_reference(published, path), path, spontaneous, "variants")
    assert check(again, DATASETS["signals"]) == []
    for name in again.variables:
        np.testing.assert_array_equal(again[name].values, published[name].values, err_msg=name)
    assert set(REFERENCE_VARIABLES) <= set(again.variables)
    assert {k: v for k, v in again.attrs.items() if k not in ("created", "date_created")} == \
        {k: v for k, v in published.attrs.items() if k not in ("created", "date_created")}


def test_the_signals_of_another_reference_are_refused():
    published = syn.cached_datasets()[0]["signals"]
    with pytest.raises(DatasetError, match="reference_run"):
        carried_reference(published, "phi~0.5")
