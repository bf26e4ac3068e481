"""The workflow config as every reader gets it (docs/workflow.md): numbers in any notation
(granwaves.yamlfile), then checked against the workflow's schema with one short line per
problem, naming the key and what is allowed ('did you mean' for a misspelt key), before
anything plans runs.

The workflow calls `prepare_workflow_config` on the config Snakemake loaded, before
Snakemake's own validation (which prints the whole schema beside its first error); the
`workflow-*` commands read their config with `read_workflow_config`, so both say the same.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlparse

from granwaves.errors import InputFileError, PlanError, did_you_mean
from granwaves.yamlfile import numbers_in_any_notation, read_yaml

#: The workflow's schema, in the checkout this package is imported from (the workflow puts
#: its own src/ first on the path). An installed package without the workflow has none, and
#: its configs are checked by the planner alone.
SCHEMA = Path(__file__).resolve().parents[3] / "workflow" / "schemas" / "config.schema.yaml"
#: Longest value or schema message quoted in a problem line [characters].
MAX_QUOTE = 120


def read_workflow_config(path: str | os.PathLike) -> dict[str, Any]:
    """The workflow config in the YAML file `path`, prepared (prepare_workflow_config).
    InputFileError for a file that is missing, not YAML, not a mapping, or a run config."""
    from granwaves.config import RunConfig

    config = read_yaml(path, "workflow configuration (config/config.yaml)")
    if not isinstance(config, dict):
        raise InputFileError(f"{path}: holds {_quote(config)}; allowed: a workflow "
                             "configuration, a mapping with studies (config/config.yaml)")
    run_keys = set(RunConfig().to_dict())
    if config and "studies" not in config and set(config) <= run_keys:
        raise InputFileError(f"{path}: a run configuration (for granwaves simulate), not a "
                             "workflow configuration; allowed: a mapping with studies "
                             "(config/config.yaml)")
    with naming_file(path):
        return prepare_workflow_config(config)


@contextlib.contextmanager
def naming_file(path: str | os.PathLike) -> Iterator[None]:
    """A PlanError raised inside (by the checks or the planner) names the file `path`."""
    try:
        yield
    except PlanError as err:
        raise PlanError(err.problems, heading=f"{path}: {PlanError.heading}") from None


def prepare_workflow_config(config: dict[str, Any], schema: Path = SCHEMA,
                            error: type[Exception] = PlanError) -> dict[str, Any]:
    """`config` with its numbers in any notation made numbers (in place), checked against
    `schema`: one line per problem, raised as `error` (PlanError; the workflow passes
    Snakemake's WorkflowError, whose message Snakemake prints as it is)."""
    numbers_in_any_notation(config)
    problems = schema_problems(config, schema)
    if problems:
        plan_error = PlanError(problems)
        raise plan_error if error is PlanError else error(str(plan_error))
    return config


def schema_problems(config: Any, schema: Path = SCHEMA) -> list[str]:
    """One line per way `config` breaks `schema` (none if the schema is not there), in the
    config's order: 'key.path: what is wrong; allowed: ...'."""
    if not schema.exists():
        return []
    import jsonschema
    import yaml
    from referencing import Registry, Resource

    def retrieve(uri: str) -> Resource:
        # the schemas beside this one ($ref: run.schema.json), JSON or YAML
        return Resource.from_contents(yaml.safe_load(Path(unquote(urlparse(uri).path))
                                                     .read_text()))

    contents = {**yaml.safe_load(schema.read_text()), "$id": schema.resolve().as_uri()}
    validator = jsonschema.Draft202012Validator(contents,
                                                registry=Registry(retrieve=retrieve))
    lines: list[str] = []
    for error in validator.iter_errors(config):
        for line in _lines(error):
            if line not in lines:
                lines.append(line)
    return lines


def _lines(error) -> list[str]:
    path = ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in error.absolute_path)
    path = path.replace(".[", "[")
    prefix = f"{path}." if path else ""
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        allowed = sorted(error.schema.get("properties", {}))
        out = []
        for key in [k for k in error.instance if k not in allowed]:
            out.append(f"{prefix}{key}: unknown key (given {_quote(error.instance[key])})"
                       f"{did_you_mean(key, allowed)}; allowed: {', '.join(allowed)}")
        return out
    if error.validator == "required" and isinstance(error.instance, dict):
        needed = ", ".join(error.validator_value)
        return [f"{prefix}{key}: missing; required here: {needed}"
                for key in error.validator_value if key not in error.instance]
    return [f"{path or 'the config'}: {_quote(error.instance)}; allowed: {_allowed(error)}"]


_BOUNDS = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<",
           "minItems": "items >=", "maxItems": "items <=", "minProperties": "keys >="}


def _allowed(error) -> str:
    """What the failed schema keyword allows, in a few words."""
    kind, want = error.validator, error.validator_value
    if kind in _BOUNDS:
        return f"{_BOUNDS[kind]} {want}"
    if kind == "type":
        return f"type {want}"
    if kind == "enum":
        return f"one of {want}"
    if kind in ("oneOf", "anyOf"):
        return " or ".join(_short(json.dumps(sub)) for sub in want)
    return _short(error.message)


def _quote(value: Any) -> str:
    """A value as given (JSON for mappings and lists), cut to MAX_QUOTE characters."""
    text = json.dumps(value, default=str) if isinstance(value, dict | list) else repr(value)
    return _short(text)


def _short(text: str) -> str:
    return text if len(text) <= MAX_QUOTE else text[:MAX_QUOTE - 3] + "..."
