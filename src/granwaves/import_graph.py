"""Which of granwaves' modules each module, function or Snakemake rule file imports, read
from the source with `ast`: nothing is imported, so the workflow can compute its code stamps
(granwaves.versions) without loading numba (docs/workflow.md, "Where the code is").

An edge A -> B means that running A may import B:
- `import granwaves.x.y`, `from granwaves.x import y` (y a module or a name in x), relative
  imports, at the top of a module or inside a function;
- `importlib.import_module("granwaves.x")`, and with an f-string whose constant head names
  modules (`f"granwaves.figures.fig{n}"`: every module under that head);
- a module-level tuple or list of strings naming modules: a registry imported by name (the
  CLI's COMMAND_MODULES);
- the packages above each imported module (importing granwaves.x.y runs granwaves.x's
  __init__).

Standard library only.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterable
from pathlib import Path

PACKAGE = "granwaves"
PACKAGE_DIR = Path(__file__).resolve().parent
_DEFINITIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def modules(package_dir: Path = PACKAGE_DIR) -> dict[str, Path]:
    """{dotted module name: source file} of every module and package under package_dir."""
    out = {}
    for file in sorted(package_dir.rglob("*.py")):
        parts = file.relative_to(package_dir).with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "__init__" else parts
        out[".".join((PACKAGE, *parts))] = file
    return out


def _parse(file: Path) -> ast.Module:
    return ast.parse(file.read_text(), str(file))


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The absolute module a `from ... import` statement names."""
    if not node.level:
        return node.module or ""
    base = module.split(".")
    base = base[:len(base) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def _import_module_target(call: ast.Call) -> tuple[str, bool] | None:
    """(name, is_prefix) of an importlib.import_module call's first argument, if constant
    (or an f-string with a constant head: is_prefix)."""
    func = call.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
    if name != "import_module" or not call.args:
        return None
    arg = call.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return arg.value, False
    if isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
        return str(arg.values[0].value), True
    return None


def _registry_strings(tree: ast.Module) -> list[str]:
    """The strings of module-level tuple/list assignments (registries of module names)."""
    out = []
    for node in tree.body:
        value = getattr(node, "value", None)
        if isinstance(node, ast.Assign | ast.AnnAssign) and isinstance(value, ast.Tuple | ast.List):
            out += [e.value for e in value.elts
                    if isinstance(e, ast.Constant) and isinstance(e.value, str)]
    return out


def _named(nodes: Iterable[ast.AST], module: str, is_package: bool,
           known: dict[str, Path]) -> set[str]:
    """The package's modules that the import statements and calls among `nodes` name."""
    names: set[str] = set()
    prefixes: list[str] = []
    for node in nodes:
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node)
            names.add(base)
            names.update(f"{base}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Call):
            target = _import_module_target(node)
            if target and target[1]:
                prefixes.append(target[0])
            elif target:
                names.add(target[0])
    found = {n for n in names if n in known}
    found |= {m for p in prefixes if p.startswith(f"{PACKAGE}.") for m in known
              if m.startswith(p)}
    return _with_parents(found, known) - {module}


def _with_parents(names: set[str], known: dict[str, Path]) -> set[str]:
    out = set(names)
    for name in names:
        parts = name.split(".")
        out.update(".".join(parts[:i]) for i in range(1, len(parts)))
    return {n for n in out if n in known}


def module_imports(module: str, known: dict[str, Path]) -> set[str]:
    """The package's modules that `module` may import (module docstring)."""
    file = known[module]
    tree = _parse(file)
    found = _named(ast.walk(tree), module, file.name == "__init__.py", known)
    registry = {s for s in _registry_strings(tree) if s in known}
    return (found | _with_parents(registry, known)) - {module}


def function_imports(module: str, function: str, known: dict[str, Path]) -> set[str]:
    """What calling `module.function` may import: the module's top-level imports (its
    import runs them), those inside the function and inside the module's functions and
    classes it names, and `module` itself."""
    file = known[module]
    tree = _parse(file)
    defs = {n.name: n for n in tree.body if isinstance(n, _DEFINITIONS)}
    if function not in defs:
        raise KeyError(f"{module}:{function}: no such top-level function")
    top = [n for n in tree.body if not isinstance(n, _DEFINITIONS)]
    nodes = [n for stmt in top for n in ast.walk(stmt)]
    todo, seen = [function], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        body = list(ast.walk(defs[name]))
        nodes += body
        todo += [n.id for n in body if isinstance(n, ast.Name) and n.id in defs]
    is_package = file.name == "__init__.py"
    return _named(nodes, module, is_package, known) | _with_parents({module}, known)


def graph(package_dir: Path = PACKAGE_DIR) -> dict[str, set[str]]:
    """{module: the package's modules it may import} over every module of the package."""
    known = modules(package_dir)
    return {m: module_imports(m, known) for m in known}


def closure(entries: Iterable[str], package_dir: Path = PACKAGE_DIR) -> set[str]:
    """Every module that running the entries may import, themselves included. An entry is a
    module ("granwaves.x.y") or a function ("granwaves.x.y:name", see function_imports)."""
    known = modules(package_dir)
    todo: list[str] = []
    expanded: set[str] = set()   # a function's module: only what the function imports
    for entry in entries:
        module, _, function = entry.partition(":")
        if module not in known:
            raise KeyError(f"{entry}: no module {module} under {package_dir}")
        if function:
            expanded.add(module)
            todo += sorted(function_imports(module, function, known) - {module})
        else:
            todo.append(module)
    return _closure_of(todo, known, expanded) | expanded


def _closure_of(todo: list[str], known: dict[str, Path], seen: set[str] | None = None
                ) -> set[str]:
    seen = set(seen or ())
    while todo:
        module = todo.pop()
        if module not in seen:
            seen.add(module)
            todo += sorted(module_imports(module, known) - seen)
    return seen


#: A Python import statement of a Snakemake file, with its parenthesised continuation.
_SMK_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+\S+[ \t]+import[ \t]+(?:\([^)]*\)|[^\n]*)"
                         r"|import[ \t]+[^\n]*)", re.MULTILINE)


def rule_file_imports(file: Path, package_dir: Path = PACKAGE_DIR) -> set[str]:
    """The package's modules that a Snakemake file (Snakefile, *.smk) imports in its Python
    lines (Snakemake's own syntax is skipped: only import statements are read)."""
    known = modules(package_dir)
    nodes: list[ast.AST] = []
    for match in _SMK_IMPORT.finditer(file.read_text()):
        try:
            nodes += ast.walk(ast.parse(match.group(0).strip()))
        except SyntaxError:
            continue
    return _named(nodes, "", False, known)


def rule_files_closure(files: Iterable[Path], package_dir: Path = PACKAGE_DIR) -> set[str]:
    """Every module that building the workflow's DAG from these rule files may import."""
    known = modules(package_dir)
    direct = set().union(*(rule_file_imports(f, package_dir) for f in files))
    return _closure_of(sorted(direct), known)


def third_party_imports(module: str, package_dir: Path = PACKAGE_DIR) -> set[str]:
    """The top-level names of the modules outside the package that `module` imports."""
    known = modules(package_dir)
    out = set()
    for node in ast.walk(_parse(known[module])):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module.split(".")[0])
    return out - {PACKAGE}
