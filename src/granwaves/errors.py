"""The errors granwaves raises for input it refuses, in one place.

    GranwavesError          base: the `granwaves` command line catches it, prints one line
    ├── ConfigError         run parameters (granwaves.config.RunConfig)
    ├── ModelInputError     input of the continuum model (granwaves.continuum)
    ├── ContractError       a file, or values to build one, not as granwaves.contract declares
    ├── AnalysisError       run files and signals the analysis refuses (granwaves.analysis)
    ├── SweepError          sweep axes and their values (granwaves.pipeline.sweep)
    ├── PlanError           a workflow config that cannot become runs (granwaves.pipeline)
    ├── StaleRunError       a run on disk that is not the run planned at its path
    ├── DatasetError        analyses and datasets that cannot be reduced (granwaves.datasets)
    ├── InputFileError      a file given that is missing, unreadable or not of its kind
    ├── OutputFileError     an output that cannot be written, or would replace a file unasked
    └── StalePhysicsError   a run file made by another version of the engine's physics

Each message names the key, the value and what is allowed. An error holds one message per
problem (`problems`), so that a config with three bad keys says all three at once. They are
ValueErrors: every one is a refusal of a value. A simulation that fails on valid input
(granwaves.engine's BlowUpError) is not one of them.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence


def did_you_mean(key: object, allowed: Sequence[str]) -> str:
    """' (did you mean 'x'?)' for the allowed name closest to a misspelt key, else ''."""
    close = difflib.get_close_matches(str(key), allowed, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class GranwavesError(ValueError):
    """Input granwaves refuses. problems: one message per bad key (a str is one problem)."""

    #: What the problems are about, printed before the list (none: the message alone).
    heading: str | None = None

    def __init__(self, problems: str | Sequence[str], heading: str | None = None):
        """heading: in place of the class's (e.g. to name the file the problems are in)."""
        self.problems = [problems] if isinstance(problems, str) else [str(p) for p in problems]
        if heading is not None:
            self.heading = heading
        if self.heading is None:
            text = "; ".join(self.problems)
        else:
            text = f"{self.heading}:\n  - " + "\n  - ".join(self.problems)
        super().__init__(text)

    def one_line(self) -> str:
        """The message on one line (heading: problem; problem), for the command line."""
        body = "; ".join(self.problems)
        return body if self.heading is None else f"{self.heading}: {body}"


class ConfigError(GranwavesError):
    """Invalid run parameters."""

    heading = "invalid run configuration"


class ModelInputError(GranwavesError):
    """Invalid input to the continuum model."""

    heading = "invalid continuum-model input"


class ContractError(GranwavesError):
    """A file, or the values given to build one, that do not match the contract
    (granwaves.contract)."""


class AnalysisError(GranwavesError):
    """A run file or signal the analysis refuses."""


class SweepError(GranwavesError):
    """A sweep axis or value that cannot be expanded or named in a path."""


class PlanError(GranwavesError):
    """A workflow config that cannot be turned into runs, or a planned run that disagrees
    with the one already on disk."""

    heading = "invalid workflow configuration"


class DatasetError(GranwavesError):
    """Analyses or datasets that cannot be reduced; the message names the run and what is
    missing."""


class StaleRunError(GranwavesError):
    """Runs on disk whose recorded config differs from what the plan now wants at their
    paths (granwaves.pipeline.recorded)."""

    heading = ("runs on disk differ from the runs the config now plans at their paths (a "
               "path names values relative to its study's base: docs/workflow.md); move "
               "each folder named aside to keep it, or delete it to rerun it, or restore the "
               "config it was made with")


class InputFileError(GranwavesError):
    """A file given on the command line or in a config that is missing, cannot be read, or
    is not the kind of file asked for (not YAML, not netCDF, a run config where a workflow
    config belongs); the message names the file (and the line, for YAML)."""


class OutputFileError(GranwavesError):
    """An output that cannot be written, or that would replace an existing file unasked;
    the message names the file."""


class StalePhysicsError(GranwavesError):
    """Run files on disk made by another version of the engine's physics
    (granwaves.pipeline.code_versions)."""

    heading = ("run files on disk were made by another version of the engine's physics "
               "(granwaves.versions.PHYSICS_VERSION); move each file named aside to keep it, "
               "or delete it to rerun it, or check out the code it was made with")
