"""comparison.md's sections at matched state (docs/analysis.md, "Comparisons at matched
phi"): every comparison between two conditions made at one bulk phi (the target phi of the
condition compared with), each run corrected to it by the local slope of its quantity
against the runs' own phi_bulk (datasets.matched, analysis.matched); the slopes, the
correction and its error shown, the p-value a Welch t-test; the kappa_n convergence; the
paper's "insensitive" and "coincides" restated as those tests (the README quotes that
section's rows as they are: tests/test_readme_claims.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import xarray as xr

from granwaves.analysis.matched import (
    LogSlope,
    MatchedRatio,
    Runs,
    matched_ratio,
    matched_value,
)
from granwaves.datasets.conditions import condition_values, in_condition_group
from granwaves.datasets.labels import condition_label, dataset_condition_labels, number
from granwaves.datasets.matched import (
    forced_peaks,
    forced_quantity,
    mode_quantity,
    model_quantity,
    nominal_phi,
    slope_near,
    spontaneous_quantity,
)

#: A claim of the paper is rejected where its test's p falls below this.
CLAIM_SIGNIFICANCE = 0.01
#: The paper's claims, as comparison.md's claims section names them.
INSENSITIVE = "insensitive to e and to the spring constants"
COINCIDES = "resonance coincides with omega*"
PREDICTED = "omega* coincides with the model's mode 2 pi c / H (no adjustable parameter)"
#: Swept keys of the kappa_n convergence (the normal stiffness; the tangential follows it).
KN_KEY = "kn"


def _percent(log_ratio: float, err: float | None = None) -> str:
    text = f"{math.expm1(log_ratio):+.1%}"
    return text if err is None else f"{text} +- {err:.1%}"


def _p(m: MatchedRatio) -> str:
    dof = "normal" if math.isinf(m.dof) else f"Student-t {m.dof:.3g} dof"
    return f"p = {number(m.p_value, 2)} ({dof})"


def _matched_cells(m: MatchedRatio) -> tuple[str, str, str, str]:
    """(as measured, phi_bulk offset, correction, matched ratio and its test)."""
    return (_percent(math.log(m.raw_ratio)), f"{m.dx:+.4f}",
            _percent(m.correction, m.correction_stderr),
            f"{m.ratio:.3f} ({_percent(math.log(m.ratio), m.log_stderr)}); {_p(m)}")


class MatchedState:
    """The runs of every compared quantity, and their local slopes at each phi compared at.

    spontaneous, forced, dispersion (None: no mode rows), continuum (None: no model rows):
    the datasets; scan_group: the phi scan whose neighbouring conditions give the slopes;
    reference: the reference condition; variants_group: the conditions compared with it.
    """

    def __init__(self, spontaneous: xr.Dataset, forced: xr.Dataset,
                 dispersion: xr.Dataset | None, scan_group: str, reference: str,
                 continuum: xr.Dataset | None = None, variants_group: str = "variants"):
        self.variants_group = variants_group
        self.spontaneous = spontaneous
        self.labels = dataset_condition_labels(spontaneous)
        self.reference = reference
        phis = nominal_phi(spontaneous)
        self.phi_at = phis.get(reference, math.nan)
        in_scan = in_condition_group(spontaneous, scan_group)
        self.scan = {c: phis[c] for c, ok in zip(spontaneous["condition"].values, in_scan,
                                                  strict=True) if ok and c in phis}
        self.quantities = {"omega_0": spontaneous_quantity(spontaneous,
                                                           "omega0_over_shear_rate"),
                           "Q": spontaneous_quantity(spontaneous, "quality")}
        self.model = {} if continuum is None else model_quantity(continuum, spontaneous)
        self.model_g = math.nan if continuum is None else float(
            continuum.attrs.get("model_g", math.nan))
        self.modes = [] if dispersion is None else [int(m) for m in dispersion["mode"].values]
        for n in self.modes:
            self.quantities[f"Q of mode {n}"] = mode_quantity(dispersion, spontaneous, n)
        self.peaks = forced_peaks(forced)
        self.forced = {"resonance": forced_quantity(self.peaks, "resonance"),
                       "peak": forced_quantity(self.peaks, "peak")}
        # the forced series of the phi scan's reference conditions, by their reference
        self.scan_forced = {p["condition"]: phis[p["reference"]] for p in self.peaks
                            if p["reference"] in self.scan and _default_forcing(p["point"])}
        self.sources = {**self.quantities, **self.forced, "model omega_0": self.model}
        self.forced_labels = {p["condition"]: condition_label(
            {k: v for k, v in p["point"].items() if k != "seed"}) for p in self.peaks}
        self.slopes: dict[tuple[str, float], tuple[LogSlope | None, list[str], str]] = {}

    def slope(self, quantity: str, phi_at: float) -> tuple[LogSlope | None, list[str], str]:
        """The local slope of `quantity` at target phi phi_at (slope_near), kept for the
        slopes' table; the resonance's is omega_0's (the same mode), the peak amplitude's
        from the forced series of the phi scan."""
        name = "omega_0" if quantity in ("resonance", "model omega_0") else quantity
        if (name, phi_at) not in self.slopes:
            found = slope_near(self.forced["peak"], self.scan_forced, phi_at) \
                if name == "peak" else slope_near(self.quantities[name], self.scan, phi_at)
            self.slopes[(name, phi_at)] = found
        return self.slopes[(name, phi_at)]

    def compare(self, quantity: str, a: str, b: str, quantity_b: str | None = None,
                phi_at: float | None = None) -> MatchedRatio | str:
        """quantity of condition a over quantity_b (default: the same) of condition b at
        phi_at (default: the reference's target phi), both corrected by the local slope of
        `quantity` there, or why not."""
        phi_at = self.phi_at if phi_at is None else phi_at
        slope, _, why = self.slope(quantity, phi_at)
        if slope is None:
            return f"no local slope ({why})"
        runs_a = self.sources[quantity].get(a)
        runs_b = self.sources[quantity_b or quantity].get(b)
        missing = [c for c, r in ((a, runs_a), (b, runs_b)) if r is None]
        if missing:
            return f"no runs of {', '.join(missing)}"
        return matched_ratio(runs_a, runs_b, slope, phi_at)

    def value(self, quantity: str, condition: str) -> str:
        """The condition's quantity at the reference phi (matched), with its error and its
        number of runs."""
        source = self.sources[quantity]
        slope = self.slope(quantity, self.phi_at)[0]
        if condition not in source or slope is None:
            return "not measured"
        runs: Runs = source[condition]
        m = matched_value(runs, slope, self.phi_at)
        value = math.exp(m.value)
        return f"{number(value, 3)} +- {number(value * m.stderr, 2)} ({runs.y.size} runs)"

    def label(self, condition: str) -> str:
        return self.labels.get(condition, self.forced_labels.get(condition, condition))


def _default_forcing(point: Mapping) -> bool:
    return "forcing_amplitude" not in point


def slope_rows(state: MatchedState) -> list[tuple]:
    """(quantity, d ln y / d phi_bulk, runs) of each local slope the comparisons used."""
    rows = []
    for (name, phi_at), (slope, conds, why) in sorted(state.slopes.items(),
                                                      key=lambda kv: (kv[0][1], kv[0][0])):
        what = f"d ln {name} / d phi_bulk at phi {phi_at:g}"
        if slope is None:
            rows.append((what, why, ""))
            continue
        used = "; ".join(state.label(c) for c in conds)
        rows.append((what, f"{slope.slope:.3g} +- {slope.stderr:.2g} (Student-t "
                           f"{slope.dof:.0f} dof; {slope.slope * 1e-3:+.1%} per 0.001)",
                     f"{slope.n_points} runs of {used}, phi_bulk {slope.x_low:.4f}-"
                     f"{slope.x_high:.4f}"))
    return rows


def _condition_values(state: MatchedState) -> dict[str, dict]:
    return {str(c): v for c, v in zip(state.spontaneous["condition"].values,
                                      condition_values(state.spontaneous), strict=True)}


def kn_conditions(state: MatchedState) -> list[str]:
    """The conditions that differ from the reference only by kn, stiffest last."""
    values = _condition_values(state)
    ref = values.get(state.reference, {})
    found = [c for c, v in values.items() if c != state.reference and KN_KEY in v
             and set(v) - {KN_KEY} == set(ref) - {KN_KEY}
             and all(v[k] == ref[k] for k in ref if k != KN_KEY)]
    return sorted(found, key=lambda c: values[c][KN_KEY])


def variants(state: MatchedState) -> list[str]:
    """The conditions compared with the reference at its phi: the variants group's at the
    reference's target phi and geometry, and the kn conditions."""
    values = _condition_values(state)
    ref = values.get(state.reference, {})
    in_group = dict(zip(map(str, state.spontaneous["condition"].values),
                        in_condition_group(state.spontaneous, state.variants_group),
                        strict=True))
    same = [c for c, v in values.items() if c != state.reference and in_group[c]
            and v.get("phi") == ref.get("phi")
            and all(v.get(k) == ref.get(k) for k in ("gap_height", "n_grains", "cell"))]
    return list(dict.fromkeys(same + kn_conditions(state)))


def comparison_rows(state: MatchedState) -> tuple[list[tuple], dict[str, list[tuple]]]:
    """The rows of the matched comparisons, and {claim: its rows} for the claims section."""
    rows: list[tuple] = []
    claims: dict[str, list[tuple]] = {INSENSITIVE: [], COINCIDES: [], PREDICTED: []}
    ref = state.reference

    def add(what, quantity, a, b, claim=None, quantity_b=None, phi_at=None):
        m = state.compare(quantity, a, b, quantity_b, phi_at)
        if isinstance(m, str):
            rows.append((what, m, "", "", ""))
            return
        rows.append((what, *_matched_cells(m)))
        if claim:
            verdict = ("not rejected" if m.p_value >= CLAIM_SIGNIFICANCE
                       else "rejected") + f" at p < {CLAIM_SIGNIFICANCE:g}"
            claims[claim].append((what, _matched_cells(m)[3], verdict))

    compared = variants(state)
    for c in compared:
        add(f"omega_0: {state.label(c)} / {state.label(ref)}", "omega_0", c, ref, INSENSITIVE)
    forced_ref = [p["condition"] for p in state.peaks if p["reference"] == ref
                  and _default_forcing(p["point"])]
    for p in dict.fromkeys(p["condition"] for p in state.peaks):
        peak = next(q for q in state.peaks if q["condition"] == p)
        label = state.label(p)
        add(f"forced resonance / spontaneous omega_0: {label}", "resonance", p,
            peak["reference"], COINCIDES if _default_forcing(peak["point"]) else None,
            "omega_0", float(peak["point"].get("phi", state.phi_at)))
        if forced_ref and p != forced_ref[0] and peak["reference"] in (ref, *compared):
            claim = INSENSITIVE if _default_forcing(peak["point"]) else None
            add(f"forced peak \\|chi_z\\|: {label} / {state.label(forced_ref[0])}", "peak", p,
                forced_ref[0], claim)
            if not _default_forcing(peak["point"]):
                add(f"forced resonance: {label} / {state.label(forced_ref[0])}", "resonance",
                    p, forced_ref[0])
    for c in sorted(state.scan, key=state.scan.get):
        if c in state.model:
            add(f"DEM omega_0 / model omega_0 (g = {state.model_g:g}, each run's state): "
                f"{state.label(c)}", "omega_0", c, c, PREDICTED, "model omega_0",
                state.scan[c])
    return rows, claims


def kn_rows(state: MatchedState) -> tuple[tuple, list[tuple]]:
    """The kappa_n convergence at the reference phi: (header, rows), one column per
    stiffness (the reference's and each condition that differs from it only by kn), each
    quantity at the reference phi and its ratio to the reference's."""
    values = _condition_values(state)
    others = kn_conditions(state)
    kn = state.spontaneous["kn"].values
    run_cond = [str(c) for c in state.spontaneous["run_condition"].values]
    ref_kn = float(kn[run_cond.index(state.reference)]) if state.reference in run_cond \
        else math.nan
    columns = [state.reference, *others]
    header = ("quantity at phi_bulk = " + f"{state.phi_at:g}", *(
        f"kappa_n x {float(values[c].get(KN_KEY, ref_kn)) / ref_kn:g} "
        f"(kn {number(float(values[c].get(KN_KEY, ref_kn)), 3)})" for c in columns))
    forced_of = {p["reference"]: p["condition"] for p in state.peaks
                 if _default_forcing(p["point"])}
    rows = []
    quantities = ["omega_0", "Q", *(f"Q of mode {n}" for n in state.modes)]
    for q in quantities:
        rows.append((q, *(_kn_cell(state, q, c, state.reference) for c in columns)))
    for q, name in (("resonance", "forced resonance (phase zero) / gd"),
                    ("peak", "forced peak \\|chi_z\\| sqrt(rho P)/d")):
        rows.append((name, *(_kn_cell(state, q, forced_of.get(c, ""),
                                      forced_of.get(state.reference, "")) for c in columns)))
    return header, rows


def _kn_cell(state: MatchedState, quantity: str, condition: str, reference: str) -> str:
    value = state.value(quantity, condition)
    if condition == reference or value == "not measured":
        return value
    m = state.compare(quantity, condition, reference)
    if isinstance(m, str):
        return f"{value}; {m}"
    return f"{value}; ratio {m.ratio:.3f} ({_percent(math.log(m.ratio), m.log_stderr)}), {_p(m)}"


def claim_rows(claims: Mapping[str, list[tuple]]) -> list[tuple]:
    """(claim, test at matched phi, result, verdict) rows: the README's table of claims."""
    return [(claim, *row) for claim, found in claims.items() for row in found]


def empty_rows(rows: list[tuple], width: int, what: str) -> list[tuple]:
    return rows or [(what, *([""] * (width - 1)))]


def matched_sections(spontaneous: xr.Dataset, forced: xr.Dataset,
                     dispersion: xr.Dataset | None, scan_group: str, reference: str,
                     continuum: xr.Dataset | None = None, variants_group: str = "variants"
                     ) -> list[tuple[str, tuple, list[tuple]]]:
    """comparison.md's matched-state sections: (title, header, rows) each."""
    state = MatchedState(spontaneous, forced, dispersion, scan_group, reference, continuum,
                         variants_group)
    rows, claims = comparison_rows(state)
    kn_header, kn = kn_rows(state)
    at = f"phi_bulk = {state.phi_at:g}"
    return [
        ("Local slopes (individual runs of the phi scan's neighbouring conditions, each at "
         "its own phi_bulk)", ("quantity", "slope", "runs"), slope_rows(state)),
        ("Comparisons at matched state: every run corrected to the target phi of b (here "
         f"{at} but where named) by its quantity's local slope",
         ("comparison (a / b)", "as measured", "phi_bulk offset (a - b)",
          "correction (slope x offset)", "at matched phi: ratio; Welch t-test"),
         empty_rows(rows, 5, "no comparison")),
        (f"kappa_n convergence at {at} (each quantity at matched phi; ratio to kappa_n x 1)",
         kn_header, kn),
        (f"The paper's claims as tests at matched phi (rejected where p < "
         f"{CLAIM_SIGNIFICANCE:g}; README quotes these rows)",
         ("claim", "test (a / b at matched phi)", "result", "verdict"),
         empty_rows(claim_rows(claims), 4, "no test")),
    ]
