"""Every file the stages exchange, by name: the run file, the analysis files and the eight
datasets, each with its spec."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from granwaves.contract.analysis_file import (
    FORCED_ANALYSIS,
    LEES_EDWARDS_ANALYSIS,
    SPONTANEOUS_ANALYSIS,
)
from granwaves.contract.build import build, dataset_attrs
from granwaves.contract.bulk import BULK
from granwaves.contract.bulk_viscosity import G
from granwaves.contract.continuum import CONTINUUM
from granwaves.contract.dispersion import DISPERSION
from granwaves.contract.estimators import (
    ESTIMATORS,
    SPECTRUM_ESTIMATE_BY_NAME,
    SPONTANEOUS_ESTIMATES,
)
from granwaves.contract.forced import FORCED
from granwaves.contract.rheology import RHEOLOGY
from granwaves.contract.run_file import (
    CONFIG_KEYS,
    PARAMETER_UNITS,
    RUN_ATTRIBUTES,
    RUN_FILE,
    RUN_SCALARS,
    SIGNAL_LABEL_KEYS,
)
from granwaves.contract.signals import SIGNALS
from granwaves.contract.spontaneous import SPONTANEOUS

#: The datasets under results/datasets/, by kind (`granwaves workflow-reduce KIND`).
DATASETS = {"spontaneous": SPONTANEOUS, "forced": FORCED, "rheology": RHEOLOGY,
            "continuum": CONTINUUM, "signals": SIGNALS, "dispersion": DISPERSION,
            "bulk": BULK, "bulk_forced": FORCED, "g": G}
#: Every spec, by the file it declares.
FILES = {"run.nc": RUN_FILE, "analysis.nc (spontaneous)": SPONTANEOUS_ANALYSIS,
         "analysis.nc (forced)": FORCED_ANALYSIS,
         "analysis.nc (spontaneous, lees_edwards)": LEES_EDWARDS_ANALYSIS,
         **{f"{kind}.nc": spec for kind, spec in DATASETS.items()}}


def _check_selections() -> None:
    """Every selection of names above names something the contract declares."""
    known = {"RUN_SCALARS": (RUN_SCALARS, RUN_ATTRIBUTES),
             "SIGNAL_LABEL_KEYS": (SIGNAL_LABEL_KEYS, SPONTANEOUS.variable_entries()),
             "CONFIG_KEYS": (CONFIG_KEYS, PARAMETER_UNITS),
             "SPONTANEOUS_ESTIMATES": (SPONTANEOUS_ESTIMATES, SPECTRUM_ESTIMATE_BY_NAME),
             "ESTIMATORS": ([e.variable for e in ESTIMATORS], SPECTRUM_ESTIMATE_BY_NAME)}
    for what, (names, declared) in known.items():
        unknown = [n for n in names if n not in declared]
        if unknown:
            raise RuntimeError(f"contract.{what}: {unknown} not declared by the contract")


_check_selections()


def build_dataset(kind: str, variables: Mapping[str, Any], history: str,
                  attrs: Mapping[str, Any] | None = None, **kw):
    """Dataset `kind` (DATASETS) from {name: values}, the command that made it and its own
    attributes (those its spec declares beyond every dataset's); kw: build's extra_attrs and
    fields. Here, not in build.py, so that what builds a run or an analysis file does not
    import the datasets' specs (the analysis files' code stamp would change with them:
    granwaves.versions)."""
    spec = DATASETS[kind]
    return build(spec, variables, {**dataset_attrs(spec, history), **(attrs or {})}, **kw)
