"""Conditions named by their physics and numbers as a reader writes them
(granwaves.datasets.labels)."""

from __future__ import annotations

import pytest

from granwaves.datasets.labels import condition_label, condition_labels, number


@pytest.mark.parametrize("value, digits, text", [
    (1672.3, 2, "1.7 x 10^3"), (836.0, 2, "836"), (0.78, 2, "0.78"), (5.3e-5, 2, "5.3 x 10^-5"),
    (0.00031, 2, "0.00031"), (99999.0, 2, "1 x 10^5"), (-2.5e6, 3, "-2.5 x 10^6"),
    (float("nan"), 2, "nan"), (0.0, 2, "0"),
])
def test_numbers_read_as_a_reader_writes_them(value, digits, text):
    assert number(value, digits) == text


def test_numbers_in_tex():
    assert number(1672.3, tex=True) == r"1.7\times10^{3}"


def test_a_condition_is_named_by_its_physics_not_its_path():
    point = {"gap_height": 80.0, "kn": 30000.0, "max_overlap": 0.2, "n_grains": 8000,
             "phi": 0.74, "record_strain": 480.0}
    assert condition_label(point) == "H = 80 d, phi = 0.74, k_n = 3 x 10^4"
    assert condition_label({"phi": 0.78, "restitution": 0.9, "seed": 2}) \
        == "phi = 0.78, e = 0.9, replica 2"
    assert condition_label({"phi": 0.78, "omega_ratio": [0.4, 0.97],
                            "forcing_amplitude": 0.0288}) \
        == "phi = 0.78, F = 0.0288 P/d, omega/omega* = 0.4, 0.97"
    assert condition_label({}) == "the base condition"
    assert condition_label({"phi": 0.78}, tex=True) == r"$\phi$ = 0.78"


def test_labels_that_would_coincide_name_their_numerics_too():
    """Two conditions that differ only in a numerics key (here the grain count) keep
    apart; the others stay short."""
    labels = condition_labels([{"phi": 0.78, "n_grains": 400}, {"phi": 0.78, "n_grains": 800},
                               {"phi": 0.76}])
    assert labels == ["phi = 0.78, N = 400", "phi = 0.78, N = 800", "phi = 0.76"]


def test_a_lees_edwards_condition_names_its_cell_and_its_period():
    from granwaves.datasets.labels import condition_label

    point = {"cell": "lees_edwards", "gap_height": 80.0, "phi": 0.78, "restitution": 0.9}
    assert condition_label(point) == "Lees-Edwards, L_z = 80 d, phi = 0.78, e = 0.9"
    assert condition_label({"cell": "lees_edwards"}) == "Lees-Edwards"
    assert condition_label({"gap_height": 80.0, "phi": 0.78}) == "H = 80 d, phi = 0.78"
