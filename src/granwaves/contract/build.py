"""The one builder every writer goes through: a file's xarray Dataset from plain
{name: values} mappings and its spec, which gives each variable its dims, units, long_name
and fixed attributes (contract.units.cf_attrs: UDUNITS `units`, `unit_scale`). A name the
spec does not declare, or a required one missing, is refused (ContractError).

Imports xarray only when called.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from granwaves.contract import units
from granwaves.contract.discovery import CONVENTIONS, REFERENCES, discovery_attrs
from granwaves.contract.records import Entry, FileSpec
from granwaves.errors import ContractError

#: Name endings of the variables that qualify others (ACDD coverage_content_type).
QUALITY_SUFFIXES = ("_stderr", "status", "_message", "_method", "_birge_ratio", "_dof",
                    "_chi2_per_dof", "_error_scale", "_between_sd", "_failures",
                    "stationarity_passed", "_n_replicas")


def coverage(e: Entry, coordinate: bool) -> str:
    """The ACDD coverage_content_type of an entry: its own, else coordinate / quality
    information (errors, statuses, fit diagnostics) / model result (every simulated or
    modelled value)."""
    if e.coverage:
        return e.coverage
    if coordinate:
        return "coordinate"
    return "qualityInformation" if e.name.endswith(QUALITY_SUFFIXES) else "modelResult"


def fill(template: str, fields: Mapping[str, str]) -> str:
    """A long_name with its <field> placeholders replaced by `fields`."""
    for key, value in fields.items():
        template = template.replace(f"<{key}>", value)
    return template


def variable_attrs(e: Entry, coordinate: bool, fields: Mapping[str, str] = {}) -> dict:
    """The attributes the spec gives a variable (without its extra_attrs)."""
    return {**units.cf_attrs(e.units), "long_name": fill(e.long_name, fields),
            "coverage_content_type": coverage(e, coordinate), **e.fixed_attrs}


def build(spec: FileSpec, variables: Mapping[str, Any], attrs: Mapping[str, Any], *,
          extra_attrs: Mapping[str, Mapping[str, Any]] | None = None,
          fields: Mapping[str, str] | None = None):
    """The Dataset of `spec` from {name: values} (coordinates included; an optional entry may
    be left out), the global attributes {name: value} (every one the spec declares),
    extra_attrs {variable: {attribute: value}} (the entry's extra_attrs, each given) and
    fields {placeholder: text} for the long names."""
    import numpy as np
    import xarray as xr

    declared = spec.variable_entries()
    _same_names(f"{spec.title} variables", variables,
                {n for n, e in declared.items() if not e.optional}, set(declared))
    if not spec.attributes_elsewhere:
        _same_names(f"{spec.title} attributes", attrs, set(spec.attribute_entries()),
                    set(spec.attribute_entries()))
    extra_attrs, fields = extra_attrs or {}, fields or {}
    coords = set(spec.coordinate_names())
    for name in variables:
        want, given = set(declared[name].extra_attrs), set(extra_attrs.get(name, {}))
        if given != want:
            raise ContractError(f"{spec.title} {name}: attributes {sorted(given)}; allowed: "
                                f"{sorted(want)} (its spec's extra_attrs)")
    unknown = sorted(set(extra_attrs) - set(variables))
    if unknown:
        raise ContractError(f"{spec.title} extra_attrs: {unknown} not among the variables")

    def triple(name):
        e = declared[name]
        values = np.asarray(variables[name])
        fixed = {k: (np.asarray(v, dtype=values.dtype) if isinstance(v, tuple) else v)
                 for k, v in e.fixed_attrs.items()}
        return e.dims, values, {**variable_attrs(e, name in coords, fields), **fixed,
                                **extra_attrs.get(name, {})}

    order = [n for n in declared if n in variables]
    ds = xr.Dataset(data_vars={n: triple(n) for n in order if n not in coords},
                    coords={n: triple(n) for n in order if n in coords}, attrs=dict(attrs))
    for name in ds.coords:  # CF: a coordinate variable has no _FillValue (NaN stays NaN)
        ds[name].encoding["_FillValue"] = None
    return ds


def dataset_attrs(spec: FileSpec, history: str) -> dict[str, str]:
    """The attributes every dataset carries: provenance (the commit, the reduction code's
    hash), history, the CF source and references, and the discovery metadata."""
    from granwaves.io import provenance_attrs
    from granwaves.versions import REDUCTION_ATTR, reduction_code

    provenance = provenance_attrs()
    source = (f"granwaves {provenance['granwaves_version']} (commit "
              f"{provenance['git_commit']}): 2D DEM of a granular Couette cell, its spectral "
              "and lock-in analysis and the continuum model")
    return {**provenance, "Conventions": CONVENTIONS, "history": history,
            REDUCTION_ATTR: reduction_code(), "source": source, "references": REFERENCES,
            **discovery_attrs(spec, provenance["created"])}


def _same_names(what: str, given: Mapping, required: set, declared: set) -> None:
    missing = [n for n in required if n not in given]
    extra = [n for n in given if n not in declared]
    if missing or extra:
        raise ContractError(f"{what}: missing {sorted(missing)}, not in the contract "
                            f"{sorted(extra)}; allowed: exactly the names of its spec "
                            "(granwaves.contract, docs/run-file.md)")

