"""The records a file's spec is made of: an Entry per variable or attribute, Sections of
them (the headings of the docs page), a FileSpec per kind of file; and the omega* estimator
records.

Pure Python: importing the contract imports neither numba nor xarray.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

#: The title of the Section that holds a file's coordinates.
COORDINATES = "Coordinates"

@dataclass(frozen=True)
class Entry:
    """One variable or attribute of a file.

    dims: the variable's dimensions (() for a scalar or a global attribute); units and
    long_name: the CF attributes every variable carries (for a global attribute, the unit
    of its value, "" for text); meaning: one line for the reader. optional: present only
    where the meaning says so. fixed_attrs: further attributes of fixed value written with
    the variable; extra_attrs: further attributes whose value varies, {name: meaning}.
    family: a pattern such as "param_<key>" shared by entries rendered as one row. units:
    an expression of contract.units (how a file writes it: contract.units.cf_units).
    A long_name may hold {field} placeholders that the builder fills (e.g. {estimator}).
    coverage: the ACDD coverage_content_type ("" : from the name, contract.build).
    """

    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str
    meaning: str
    optional: bool = False
    fixed_attrs: Mapping[str, Any] = field(default_factory=dict)
    extra_attrs: Mapping[str, str] = field(default_factory=dict)
    family: str = ""
    coverage: str = ""


@dataclass(frozen=True)
class Section:
    """Entries shown under one heading, with a Markdown note (conventions) below it."""

    title: str
    entries: tuple[Entry, ...]
    note: str = ""

    @property
    def coordinates(self) -> bool:
        return self.title == COORDINATES


@dataclass(frozen=True)
class FileSpec:
    """The variables (coordinates first) and global attributes of one kind of file."""

    title: str
    intro: str
    variables: tuple[Section, ...]
    attributes: tuple[Section, ...]
    #: Where the global attributes are declared when not here (then not checked).
    attributes_elsewhere: str = ""

    def variable_entries(self) -> dict[str, Entry]:
        return {e.name: e for s in self.variables for e in s.entries}

    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(e.name for s in self.variables if s.coordinates for e in s.entries)

    def attribute_entries(self) -> dict[str, Entry]:
        return {e.name: e for s in self.attributes for e in s.entries}


@dataclass(frozen=True)
class Estimator:
    """One omega* estimator, under every name it goes by.

    name: its name in the workflow config (analysis.omega_star_estimator), the CLI
    (--estimator) and the datasets (omega_star_estimator); variable: the attribute of the
    analysis file and the variable of spontaneous.nc that hold its omega* [rad per code
    time]; method: the `estimator` of its analysis.blocks.Estimate (stored as
    <variable>_estimator); result_field: the analysis.spectra.SpontaneousSpectrum field;
    label: for figure legends and tables; description: what it measures and how its
    standard error is obtained.
    """

    name: str
    variable: str
    method: str
    result_field: str
    label: str
    description: str


@dataclass(frozen=True)
class SpectrumEstimate:
    """A measured quantity of a spontaneous spectrum, stored in the analysis file as the
    attributes <name>, <name>_stderr, _ci_low, _ci_high, _n_blocks, _estimator, _unit,
    _confidence (analysis.blocks.Estimate.as_dict)."""

    name: str
    result_field: str
    method: str
    units: str
    long_name: str
    stderr_long_name: str


def entry(name, dims, units, long_name, meaning="", **kw) -> Entry:
    """A variable's Entry; dims: a name or a tuple of names; meaning: long_name if none."""
    dims = (dims,) if isinstance(dims, str) else tuple(dims)
    return Entry(name, dims, units, long_name, meaning or long_name, **kw)


def attribute(name, units, long_name, meaning="", **kw) -> Entry:
    """A global attribute's Entry (units "" for text)."""
    return entry(name, (), units, long_name, meaning, **kw)

