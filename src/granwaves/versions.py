"""The versions of the code that makes each result, recorded in the files it makes
(docs/workflow.md, "Results know their code").

- `PHYSICS_VERSION`: the engine's physics, an integer written into every run file
  (`engine_physics_version`). Bump it with any change of the engine or of its measurements
  that changes a run's numbers (contact law, integration, forcing, wall stresses, profiles...);
  leave it for a change that keeps runs bit-identical (speed, logging, checkpoint layout).
  The workflow refuses to reuse a run file of another physics version.
- `analysis_code()` / `reduction_code()`: a hash of the source of the per-run analysis
  (written into every analysis file as `analysis_code`) and of the reductions (every
  dataset: `reduction_code`): of every module of the package that the stage's entry point
  (STAGE_ENTRIES: the function its workflow command runs) may import, found by reading the
  imports (granwaves.import_graph), so that a module added to a stage counts without a list
  to keep. It hashes the code's syntax tree without docstrings, so an edit of a comment, a
  docstring or the layout changes nothing, and any other edit counts. The workflow
  recomputes every analysis file and dataset whose recorded hash is not the current one
  (they take seconds to minutes; the runs they read are kept).

Pure Python, standard library only, nothing of the package imported to hash it: the
workflow computes the stamps when the DAG is built, without loading numba.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

from granwaves.import_graph import closure, modules

PHYSICS_VERSION = 1

#: The entry point of each stage whose files record their code ("module:function", as
#: granwaves.import_graph.closure takes it): `granwaves analyse` (analysis files) and
#: `granwaves workflow-reduce` (datasets).
STAGE_ENTRIES = {"analysis": "granwaves.analysis.commands:_analyse",
                 "reduction": "granwaves.pipeline.commands:_reduce"}

#: The attributes that record them: run files, analysis files, datasets.
PHYSICS_ATTR = "engine_physics_version"
ANALYSIS_ATTR = "analysis_code"
REDUCTION_ATTR = "reduction_code"

_PACKAGE = Path(__file__).resolve().parent


def _without_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return tree


def stage_sources(stage: str, package: Path = _PACKAGE) -> tuple[str, ...]:
    """The source files (relative to `package`, in path order) of every module the stage's
    entry point may import."""
    files = modules(package)
    return tuple(sorted(files[m].relative_to(package).as_posix()
                        for m in closure([STAGE_ENTRIES[stage]], package)))


@functools.cache
def code_hash(sources: tuple[str, ...], package: Path = _PACKAGE) -> str:
    """16 hex digits: sha256 over each source file under `package` named by `sources`, in
    the order given, of its name and its syntax tree without docstrings."""
    digest = hashlib.sha256()
    for name in sources:
        file = package / name
        tree = _without_docstrings(ast.parse(file.read_text(), str(file)))
        digest.update(name.encode())
        digest.update(ast.dump(tree).encode())
    return digest.hexdigest()[:16]


def stage_code(stage: str, package: Path = _PACKAGE) -> str:
    """The hash of the stage's code (STAGE_ENTRIES)."""
    return code_hash(stage_sources(stage, package), package)


def analysis_code() -> str:
    return stage_code("analysis")


def reduction_code() -> str:
    return stage_code("reduction")
