"""A reproduction's headline numbers beside the published ones (`granwaves
reproduction-check`, docs/results.md): side by side, with their combined error and a verdict
per number.

The numbers compared are one table, `HEADLINES`: (dataset, variable, selection). A variable
with one dimension (after its selection) gives one row per entry, matched between the two
studies by the entry's coordinate (a run path, a phi); a variable the dataset does not hold
gives one row saying so, so the table can name numbers that only some datasets carry. Its
standard error is the variable `<variable>_stderr` where the dataset has one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.lockin import phase_zero_resonance
from granwaves.datasets.cf import open_dataset
from granwaves.datasets.model import forced_series

#: A difference within this many combined standard errors agrees.
AGREE_SIGMAS = 3.0
NOT_IN_DATASET = "not in this dataset"


@dataclass(frozen=True)
class Headline:
    """One number (or one per entry) of a study to compare.

    dataset: the file stem under <root>/datasets; variable: its name there (or that of
    `derive`'s result); select: coordinate values to select first (xarray .sel); derive:
    instead of reading the variable, compute a Dataset holding it (and `<variable>_stderr`)
    from the dataset; label: what it is, for the table.
    """

    dataset: str
    variable: str
    label: str
    select: Mapping[str, object] = field(default_factory=dict)
    derive: Callable[[xr.Dataset], xr.Dataset] | None = None


def forced_resonance(forced: xr.Dataset) -> xr.Dataset:
    """Per forced series (its path without omega_ratio, dim `series`): the phase-zero
    resonance of u_hat_z in units of the reference's omega* (`resonance_over_omega_star`,
    with its standard error; NaN where the phase does not cross zero)."""
    names, values, errors = [], [], []
    for name, idx in sorted(forced_series(forced).items()):
        pts = forced.isel(point=idx)
        res = phase_zero_resonance(pts["omega_ratio"].values, pts["phase_z"].values,
                                   pts["phase_z_stderr"].values)
        ok = res["status"] == "ok"
        names.append(name)
        values.append(res["omega"] if ok else math.nan)
        errors.append(res["stderr"] if ok else math.nan)
    return xr.Dataset({"resonance_over_omega_star": ("series", values),
                       "resonance_over_omega_star_stderr": ("series", errors)},
                      coords={"series": names})


HEADLINES = (
    Headline("rheology", "phi_c", "f(phi) = b^2 / (phi_c - phi)^2: phi_c"),
    Headline("rheology", "b", "f(phi): b"),
    Headline("rheology", "mu_c", "mu(phi): mu_c"),
    Headline("rheology", "delta_mu", "mu(phi): delta_mu"),
    Headline("rheology", "a", "mu(phi): a"),
    Headline("rheology", "omega_star_exponent", "omega* ~ (phi_c - phi)^exponent: exponent"),
    Headline("rheology", "omega_star_prefactor", "omega* power law: prefactor"),
    Headline("spontaneous", "omega0_oscillator", "omega_0 of the damped-oscillator fit "
             "[code units]"),
    Headline("spontaneous", "quality_oscillator", "Q of the damped-oscillator fit"),
    Headline("spontaneous", "omega_star", "omega* / gamma_dot (the study's estimator)"),
    Headline("forced", "resonance_over_omega_star", "forced resonance (phase of u_hat_z "
             "crossing zero) / omega*", derive=forced_resonance),
    Headline("continuum", "g_fitted", "bulk viscosity g fitted to |chi_z|"),
)


@dataclass(frozen=True)
class Row:
    """One compared number: values and standard errors (NaN: none), or a note."""

    headline: Headline
    entry: str
    published: float = math.nan
    published_stderr: float = math.nan
    reproduced: float = math.nan
    reproduced_stderr: float = math.nan
    note: str = ""

    @property
    def combined_stderr(self) -> float:
        return math.hypot(self.published_stderr, self.reproduced_stderr)

    @property
    def sigmas(self) -> float:
        """|difference| in combined standard errors (NaN without an error)."""
        err = self.combined_stderr
        diff = abs(self.published - self.reproduced)
        return diff / err if err > 0 else math.nan

    @property
    def verdict(self) -> str:
        if self.note:
            return self.note
        a, b = self.published, self.reproduced
        if math.isnan(a) and math.isnan(b):
            return "undefined in both"
        if math.isnan(a) or math.isnan(b):
            return "DIFFERS: undefined in one"
        if a == b:
            return "agrees (equal)"
        if not self.combined_stderr > 0:
            return "no error to judge by"
        return "agrees" if self.sigmas <= AGREE_SIGMAS else "DIFFERS"

    @property
    def differs(self) -> bool:
        return self.verdict.startswith("DIFFERS")


def _entries(ds: xr.Dataset | None, h: Headline) -> dict[str, tuple[float, float]] | str:
    """{entry label: (value, stderr)} of a headline in one dataset, or why there is none."""
    if ds is None:
        return "dataset missing"
    if h.derive is not None:
        try:
            ds = h.derive(ds)
        except KeyError as err:
            return f"{NOT_IN_DATASET} ({err} missing)"
    if h.variable not in ds:
        return NOT_IN_DATASET
    try:
        value = ds[h.variable].sel(h.select)
    except (KeyError, ValueError):
        return f"{NOT_IN_DATASET} (selection {dict(h.select)})"
    name = f"{h.variable}_stderr"
    stderr = ds[name].sel(h.select) if name in ds else xr.full_like(value, np.nan, float)
    if value.ndim == 0:
        return {"": (float(value), float(stderr))}
    if value.ndim > 1:
        return f"not comparable: dims {value.dims} after the selection"
    dim = value.dims[0]
    labels = [str(v) for v in value[dim].values] if dim in value.coords \
        else [str(i) for i in range(value.sizes[dim])]
    return {f"{dim}={lab}": (float(v), float(e)) for lab, v, e in
            zip(labels, value.values, stderr.values, strict=True)}


def compare_studies(published: Mapping[str, xr.Dataset | None],
                    reproduced: Mapping[str, xr.Dataset | None],
                    headlines=HEADLINES) -> list[Row]:
    """The rows of the comparison: {dataset stem: Dataset or None (missing)} per study."""
    rows = []
    for h in headlines:
        pub = _entries(published.get(h.dataset), h)
        rep = _entries(reproduced.get(h.dataset), h)
        if isinstance(pub, str) or isinstance(rep, str):
            note = pub if isinstance(pub, str) else rep
            which = "published" if isinstance(pub, str) else "reproduction"
            if isinstance(pub, str) and isinstance(rep, str):
                which = "both"
            rows.append(Row(h, "", note=f"{note} ({which})"))
            continue
        for entry in list(pub) + [e for e in rep if e not in pub]:
            if entry not in rep or entry not in pub:
                rows.append(Row(h, entry, note="only in the "
                                + ("published study" if entry in pub else "reproduction")))
                continue
            rows.append(Row(h, entry, *pub[entry], *rep[entry]))
    return rows


def load_study(root: str | Path, headlines=HEADLINES) -> dict[str, xr.Dataset | None]:
    """The datasets the headlines read, from <root>/datasets (None where missing)."""
    out = {}
    for name in dict.fromkeys(h.dataset for h in headlines):
        file = Path(root) / "datasets" / f"{name}.nc"
        out[name] = open_dataset(file) if file.exists() else None
    return out


def _number(value: float, stderr: float) -> str:
    if math.isnan(value):
        return "NaN"
    return f"{value:.5g}" if math.isnan(stderr) else f"{value:.5g} +- {stderr:.2g}"


def _commit(study: Mapping[str, xr.Dataset | None]) -> str:
    commits = sorted({str(ds.attrs.get("git_commit", "?")) for ds in study.values()
                      if ds is not None})
    return ", ".join(commits) or "no datasets"


def render(rows: list[Row], published_root: str, reproduced_root: str,
           published: Mapping, reproduced: Mapping) -> str:
    """The comparison as Markdown: the header (what agreement means), then the table."""
    n_diff = sum(r.differs for r in rows)
    n_judged = sum(r.verdict.startswith(("agrees", "DIFFERS")) for r in rows)
    lines = [
        f"# Reproduction check: {reproduced_root} against {published_root}", "",
        "A reproduction is a new run of the study. With the same seeds on the same kind of "
        "machine it should give the same numbers; with another seed (another packing and "
        "other noise) it is a different run, whose numbers should agree with the published "
        "ones within their combined errors, not exactly.", "",
        f"Each number: the published and the reproduced value +- its standard error, the "
        f"combined error sigma = sqrt(s_pub^2 + s_rep^2), |difference| / sigma, and the "
        f"verdict: agrees within {AGREE_SIGMAS:g} sigma, else DIFFERS. At 3 sigma about one "
        "number in 400 differs by chance.", "",
        f"Published: {published_root} (commit {_commit(published)}); reproduction: "
        f"{reproduced_root} (commit {_commit(reproduced)}).", "",
        f"**{n_diff} of {n_judged} numbers differ.**", "",
        "| dataset | quantity | entry | published | reproduced | sigma | |diff| / sigma "
        "| verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        h = r.headline
        if r.note:
            cells = ["-"] * 4
        else:
            sig = r.sigmas
            cells = [_number(r.published, r.published_stderr),
                     _number(r.reproduced, r.reproduced_stderr),
                     "-" if math.isnan(r.combined_stderr) else f"{r.combined_stderr:.2g}",
                     "-" if math.isnan(sig) else f"{sig:.2f}"]
        lines.append(f"| {h.dataset} | {h.label} (`{h.variable}`) | {r.entry or '-'} | "
                     + " | ".join(cells) + f" | {r.verdict} |")
    return "\n".join(lines) + "\n"
