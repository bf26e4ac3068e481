"""docs/run-file.md, rendered from the specs (`granwaves contract --markdown >
docs/run-file.md`; a test fails when the page and the specs differ)."""

from __future__ import annotations

from granwaves.contract import units
from granwaves.contract.analysis_file import (
    DENSITY_MODE_ANALYSIS,
    FORCED_ANALYSIS,
    MODE_ANALYSIS,
    SPECTRUM_ANALYSIS,
)
from granwaves.contract.catalogue import DATASETS
from granwaves.contract.discovery import CONVENTIONS
from granwaves.contract.estimators import DEFAULT_ESTIMATOR, ESTIMATORS, SPECTRUM_ESTIMATES
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.run_file import RUN_FILE


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else "-"


def _table(section: Section, level: str, with_dims: bool) -> list[str]:
    head = ("| name | dims | units | long_name | meaning |" if with_dims
            else "| name | units | long_name | meaning |")
    lines = [f"{level} {section.title}", "", head, "|" + "---|" * (head.count("|") - 1)]
    seen = set()
    for e in section.entries:
        if e.family:
            if e.family in seen:
                continue
            seen.add(e.family)
            name = e.family
            units, long_name = _family_columns([m for m in section.entries
                                                if m.family == e.family])
        else:
            name, units, long_name = e.name, e.units, e.long_name
        meaning = "" if e.meaning == e.long_name else e.meaning
        extras = [f"`{k}` = {v}" for k, v in e.fixed_attrs.items()]
        extras += [f"`{k}`: {v}" for k, v in e.extra_attrs.items()]
        if extras:
            meaning = "; ".join(filter(None, [meaning, "attributes " + ", ".join(extras)]))
        row = [f"`{name}`"] + ([", ".join(e.dims) or "scalar"] if with_dims else [])
        row += [_cell(units), _cell(long_name), _cell(meaning)]
        lines.append("| " + " | ".join(row) + " |")
    if section.note:
        lines += ["", section.note]
    return lines + [""]


def _family_columns(members: list[Entry]) -> tuple[str, str]:
    """(units, long_name) of a family's row: the members' own where they share them (with
    the key as <key>), else a pointer to the key."""
    prefix = members[0].family.partition("<")[0]
    units = {m.units for m in members}
    long_names = {m.long_name.replace(m.name[len(prefix):], "<key>") for m in members}
    return (units.pop() if len(units) == 1 else "that of <key>",
            long_names.pop() if len(long_names) == 1 else "that of <key>")


def _file(spec: FileSpec, level: str) -> list[str]:
    lines = [f"{level} {spec.title}", "", spec.intro, ""]
    for section in spec.variables:
        lines += _table(section, level + "#", with_dims=True)
    for section in spec.attributes:
        lines += _table(section, level + "#", with_dims=False)
    return lines


def render_markdown() -> str:
    """docs/run-file.md: the run file, the omega* estimators and the datasets."""
    lines = ["# The run file and the datasets: the contract between the stages", "",
             "Generated from the specs of `src/granwaves/contract/` by `granwaves contract "
             "--markdown > docs/run-file.md`; a test fails when this page and the specs "
             "differ. Edit the specs, not this page.", ""]
    lines += _units_section()
    lines += _file(RUN_FILE, "##")
    lines += ["## The omega* estimators", "",
              "One record per estimator (`contract.estimators.ESTIMATORS`): its name in the "
              "workflow "
              "config (`analysis.omega_star_estimator`), the CLI and `omega_star_estimator`; "
              "the analysis-file attribute and spontaneous.nc variable of its omega* "
              f"[{units.ANGULAR_FREQUENCY}]; the `estimator` of its block Estimate. Default: "
              f"`{DEFAULT_ESTIMATOR}`.", "",
              "| name | variable | method | label | description |", "|---|---|---|---|---|"]
    lines += [f"| `{e.name}` | `{e.variable}` | `{e.method}` | {e.label} | {e.description} |"
              for e in ESTIMATORS]
    lines += ["", "The analysis file holds each spectrum estimate below as the attributes "
              "`<name>`, `<name>_stderr`, `_ci_low`, `_ci_high`, `_n_blocks`, `_estimator`, "
              "`_unit`, `_confidence` (95 % Student-t interval, n_blocks - 1 dof).", "",
              "| name | units | long_name | standard error |", "|---|---|---|---|"]
    lines += [f"| `{q.name}` | {q.units} | {q.long_name} | {q.stderr_long_name} |"
              for q in SPECTRUM_ESTIMATES]
    lines += [""]
    for spec in (SPECTRUM_ANALYSIS, MODE_ANALYSIS, DENSITY_MODE_ANALYSIS, FORCED_ANALYSIS):
        lines += _file(spec, "##")
    lines += ["## The datasets (results/datasets/)", "",
              "Built by `granwaves workflow-reduce`; every variable and coordinate carries "
              "`units`, `long_name` and `coverage_content_type`, and every dataset the "
              f"discovery metadata of {CONVENTIONS} (below, under Attributes).", ""]
    for spec in DATASETS.values():
        lines += _file(spec, "###")
    return "\n".join(lines).rstrip() + "\n"


def _units_section() -> list[str]:
    """The unit convention (contract.units) and its vocabulary."""
    doc = units.__doc__.split("\n\n")
    lines = ["## Units", "", *(" ".join(p.split()) + "\n" for p in doc[1:]),
             "| units (table column) | written as |", "|---|---|"]
    for expression in units.VOCABULARY:
        if expression in (units.TEXT, units.PATH):
            continue
        written = ", ".join(f"`{k}` = \"{v}\"" for k, v in units.cf_attrs(expression).items())
        lines.append(f"| {expression} | {written} |")
    return lines + [""]
