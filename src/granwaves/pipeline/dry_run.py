"""What a Snakemake dry run of the workflow schedules, read from its output
(`snakemake --dry-run --printshellcmds`): the runs its simulate jobs would make, and its job
table. `make plan` prices those runs (`granwaves workflow-estimate --dry-run-log`): what is
left to run, not the whole study.

Pure text: Snakemake is not imported (its dry run is read as the user sees it).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from granwaves.errors import PlanError

# The simulate rule's shell command (workflow/rules/simulate.smk) names its run file so.
_SIMULATE = re.compile(r"granwaves simulate \S+ -o (\S+)/run\.nc")
DRY_RUN_END = "This was a dry-run"
NOTHING_TO_DO = "Nothing to be done"


@dataclass(frozen=True)
class DryRun:
    """keys: study/path of each run a simulate job would make; job_table: Snakemake's job
    counts per rule (its text, once; empty when nothing is to be done); notes: the
    workflow's own lines (`granwaves: ...`, e.g. files remade for new code)."""

    keys: frozenset[str]
    job_table: str
    notes: tuple[str, ...] = ()


def read_dry_run(text: str, root: str) -> DryRun:
    """The runs scheduled by the dry run whose output is `text`, of the workflow whose
    results root is `root`. PlanError when the text is not a finished dry run (a workflow
    that failed before its DAG was built), naming its last lines."""
    if DRY_RUN_END not in text and NOTHING_TO_DO not in text:
        tail = " | ".join(line.strip() for line in text.strip().splitlines()[-5:])
        raise PlanError([f"the Snakemake dry run did not finish (its last lines: {tail}); "
                         "allowed: the output of `snakemake --dry-run --printshellcmds`"])
    prefix = f"{root}/runs/"
    keys = set()
    for match in _SIMULATE.finditer(text):
        folder = match.group(1)
        if not folder.startswith(prefix):
            raise PlanError([f"simulate job writes {folder}/run.nc; allowed: a run under "
                             f"{prefix} (the config's results root)"])
        keys.add(folder[len(prefix):])
    notes = tuple(line for line in text.splitlines() if line.startswith("granwaves:"))
    return DryRun(frozenset(keys), _first_job_table(text), notes)


def _first_job_table(text: str) -> str:
    """Snakemake's 'Job stats:' table, the first time it is printed (a dry run prints it
    twice)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("Job stats:"):
            end = next((j for j in range(i + 1, len(lines)) if lines[j].startswith("total")),
                       len(lines) - 1)
            return "\n".join(lines[i:end + 1])
    return ""
