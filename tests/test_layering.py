"""The import graph of src/granwaves: data flows one way (docs/workflow.md, "Where the code is").

Every module and package of granwaves sits on a layer; a module may import (at the top or
inside a function, by name as the CLI's command registry does) only from its own layer or
from lower ones. The workflow's rule files (Snakefile, workflow/rules/*.smk: the Python they
import) are the unit `workflow`, on top. The edges are granwaves.import_graph's, the same
that the code stamps hash. `python tests/test_layering.py` prints the graph between the
top-level units.
"""

from __future__ import annotations

import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from granwaves import import_graph

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "granwaves"
RULE_FILES = (ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk")))
#: The unit of the rule files.
WORKFLOW = "workflow"
#: Lowest first. Units on one layer do not import each other except as listed in SAME_LAYER.
LAYERS = (
    ("errors", "import_graph"),
    ("config", "binary_collision", "response", "io", "yamlfile", "versions"),
    ("points", "contract"),
    ("measure",),
    ("engine",),
    ("analysis", "continuum"),
    ("datasets",),
    ("figures",),
    ("pipeline", "progress"),
    ("config_cli", "cli", "__main__", "__init__"),
    (WORKFLOW,),
)
#: Imports allowed inside one layer (lower unit first).
SAME_LAYER = {("continuum", "analysis"), ("progress", "pipeline"),
              ("cli", "config_cli"), ("__main__", "cli"), ("config", "binary_collision"),
              ("config", "yamlfile")}


def unit_of(module: str) -> str:
    """The top-level unit of a module: its package under granwaves, or its module
    (__init__ for the package itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def unit_graph() -> dict[str, set[str]]:
    """{unit: units it imports}, the rule files' as WORKFLOW's. The package itself (its
    __init__, which every import runs) is no edge."""
    edges: dict[str, set[str]] = defaultdict(set)
    for module, targets in import_graph.graph(SRC).items():
        edges[unit_of(module)] |= {unit_of(t) for t in targets}
    for file in RULE_FILES:
        edges[WORKFLOW] |= {unit_of(t) for t in import_graph.rule_file_imports(file)}
    return {u: targets - {u, "__init__"} for u, targets in edges.items()}


def layer_of(unit: str) -> int:
    for i, layer in enumerate(LAYERS):
        if unit in layer:
            return i
    raise AssertionError(f"{unit}: not on any layer of tests/test_layering.py; add it")


def test_every_import_points_down():
    back = [f"{a} -> {b}" for a, targets in unit_graph().items() for b in sorted(targets)
            if layer_of(b) > layer_of(a)
            or (layer_of(b) == layer_of(a) and (a, b) not in SAME_LAYER)]
    assert not back, f"imports against the data flow: {back}"


def test_every_unit_is_on_a_layer():
    for module in import_graph.modules(SRC):
        layer_of(unit_of(module))


def test_the_graph_sees_the_command_registry_and_the_rule_files():
    graph = unit_graph()
    assert {"engine", "analysis", "continuum", "pipeline", "progress"} <= graph["cli"]
    assert {"pipeline", "progress", "analysis", "io"} <= graph[WORKFLOW]


def test_building_the_dag_imports_no_module_that_imports_numba():
    """What the rule files import, and all that imports in turn, read from the source (the
    dry-run test of tests/test_workflow_snakemake.py checks sys.modules itself)."""
    closure = import_graph.rule_files_closure(RULE_FILES, SRC)
    assert "granwaves.config" in closure
    assert not [m for m in closure if "numba" in import_graph.third_party_imports(m, SRC)]


def test_importing_the_config_loads_no_numba():
    """Building the workflow's plan reads RunConfig; it must not compile or import kernels."""
    code = "import granwaves.config, sys; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_figures_import_nothing_from_the_pipeline():
    assert "pipeline" not in unit_graph().get("figures", set())


if __name__ == "__main__":
    def order(unit):
        return layer_of(unit), unit

    for unit, targets in sorted(unit_graph().items(), key=lambda kv: order(kv[0])):
        if targets:
            print(f"{unit:<17} -> {', '.join(sorted(targets, key=order))}")
