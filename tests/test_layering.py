"""The import graph of src/granwaves: data flows one way (docs/workflow.md, "Where the code is").

Every module and package of granwaves sits on a layer; a module may import (at the top or
inside a function) only from its own layer or from lower ones. `python
tests/test_layering.py` prints the graph between the top-level units.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "granwaves"
#: Lowest first. Units on one layer do not import each other except as listed in SAME_LAYER.
LAYERS = (
    ("errors",),
    ("config", "binary_collision", "response", "io", "yamlfile", "versions"),
    ("contract", "points"),
    ("measure",),
    ("engine",),
    ("analysis", "continuum"),
    ("datasets",),
    ("figures",),
    ("pipeline", "progress"),
    ("config_cli", "cli", "__main__", "__init__"),
)
#: Imports allowed inside one layer (lower unit first).
SAME_LAYER = {("continuum", "analysis"), ("progress", "pipeline"),
              ("cli", "config_cli"), ("__main__", "cli"), ("config", "binary_collision"),
              ("config", "yamlfile")}


def unit_of(path: Path) -> str:
    """The top-level unit of a source file: its package under granwaves, or its module."""
    rel = path.relative_to(SRC)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def import_graph() -> dict[str, set[str]]:
    """{unit: units it imports} over every `import granwaves.X` / `from granwaves.X import`."""
    edges: dict[str, set[str]] = defaultdict(set)
    for file in sorted(SRC.rglob("*.py")):
        src = unit_of(file)
        for node in ast.walk(ast.parse(file.read_text(), str(file))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                parts = name.split(".")
                if parts[0] == "granwaves" and len(parts) > 1 and parts[1] != src:
                    edges[src].add(parts[1])
    return edges


def layer_of(unit: str) -> int:
    for i, layer in enumerate(LAYERS):
        if unit in layer:
            return i
    raise AssertionError(f"{unit}: not on any layer of tests/test_layering.py; add it")


def test_every_import_points_down():
    back = [f"{a} -> {b}" for a, targets in import_graph().items() for b in sorted(targets)
            if layer_of(b) > layer_of(a)
            or (layer_of(b) == layer_of(a) and (a, b) not in SAME_LAYER)]
    assert not back, f"imports against the data flow: {back}"


def test_every_unit_is_on_a_layer():
    for file in SRC.rglob("*.py"):
        layer_of(unit_of(file))


def test_importing_the_config_loads_no_numba():
    """Building the workflow's plan reads RunConfig; it must not compile or import kernels."""
    code = "import granwaves.config, sys; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_figures_import_nothing_from_the_pipeline():
    assert "pipeline" not in import_graph().get("figures", set())


if __name__ == "__main__":
    for unit, targets in sorted(import_graph().items(), key=lambda kv: layer_of(kv[0])):
        print(f"{unit:<17} -> {', '.join(sorted(targets, key=layer_of))}")
