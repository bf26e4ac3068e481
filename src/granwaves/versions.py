"""The versions of the code that makes each result, recorded in the files it makes
(docs/workflow.md, "Results know their code").

- `PHYSICS_VERSION`: the engine's physics, an integer written into every run file
  (`engine_physics_version`). Bump it with any change of the engine or of its measurements
  that changes a run's numbers (contact law, integration, forcing, wall stresses, profiles...);
  leave it for a change that keeps runs bit-identical (speed, logging, checkpoint layout).
  The workflow refuses to reuse a run file of another physics version.
- `code_hash(ANALYSIS_SOURCES)` / `code_hash(REDUCTION_SOURCES)`: a hash of the source of the
  per-run analysis (written into every analysis file as `analysis_code`) and of the reductions
  (every dataset: `reduction_code`). It hashes the code's syntax tree without docstrings, so
  an edit of a comment, a docstring or the layout changes nothing, and any other edit counts.
  The workflow recomputes every analysis file and dataset whose recorded hash is not the
  current one (they take seconds to minutes; the runs they read are kept).

Pure Python, standard library only: the workflow imports it when the DAG is built.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path

PHYSICS_VERSION = 1

#: Sources (relative to the granwaves package) that make an analysis file.
ANALYSIS_SOURCES = ("analysis", "response.py", "contract")
#: Sources that make a dataset: the analysis (the reductions call it) and the reductions.
REDUCTION_SOURCES = (*ANALYSIS_SOURCES, "datasets", "continuum")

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


@functools.cache
def code_hash(sources: tuple[str, ...], package: Path = _PACKAGE) -> str:
    """16 hex digits: sha256 over each source file under `package` named by `sources`
    (folders: their *.py, recursively), in path order, of its name and its syntax tree
    without docstrings."""
    digest = hashlib.sha256()
    for name in sources:
        root = package / name
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for file in files:
            tree = _without_docstrings(ast.parse(file.read_text(), str(file)))
            digest.update(file.relative_to(package).as_posix().encode())
            digest.update(ast.dump(tree).encode())
    return digest.hexdigest()[:16]


def analysis_code() -> str:
    return code_hash(ANALYSIS_SOURCES)


def reduction_code() -> str:
    return code_hash(REDUCTION_SOURCES)
