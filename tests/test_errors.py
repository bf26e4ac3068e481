"""The errors' hierarchy (granwaves.errors): siblings under one base that the command line
catches and prints on one line, exit status 2."""

from __future__ import annotations

import pytest

from granwaves import errors
from granwaves.cli import main

SIBLINGS = (errors.ConfigError, errors.ModelInputError, errors.ContractError,
            errors.AnalysisError,
            errors.SweepError, errors.PlanError, errors.StaleRunError, errors.DatasetError)


def test_each_error_is_a_granwaves_error_and_none_is_another():
    for cls in SIBLINGS:
        assert issubclass(cls, errors.GranwavesError)
        assert not any(issubclass(cls, other) for other in SIBLINGS if other is not cls)


def test_one_line_holds_every_problem():
    err = errors.ConfigError(["phi: 1.2; allowed: < 0.9", "kn: 'x'; allowed: a number"])
    assert str(err) == ("invalid run configuration:\n  - phi: 1.2; allowed: < 0.9\n"
                        "  - kn: 'x'; allowed: a number")
    assert err.one_line() == ("invalid run configuration: phi: 1.2; allowed: < 0.9; kn: 'x'; "
                              "allowed: a number")
    assert errors.DatasetError("rheology: ['a'] not identified").one_line() == \
        "rheology: ['a'] not identified"


@pytest.mark.parametrize("argv, names", [
    (["resonance", "--gap", "40", "--phi", "0.78", "--out", "x.nc"], "--phi-c: missing"),
    (["workflow-reduce", "rheology", "-o", "x.nc"], "['--spontaneous', '--group'] missing"),
])
def test_cli_prints_one_line_and_exits_2(argv, names, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"granwaves {argv[0]}: ") and names in err
