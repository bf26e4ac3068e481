"""YAML in, one way: every YAML that granwaves and its workflow read (run configs, workflow
configs, `--set` values) is loaded here.

- Numbers mean numbers in any common notation. PyYAML follows YAML 1.1, which reads `2e5`
  and `1.0e5` (an exponent without a dot, or without a sign) as strings, while `1.0e+5` and
  `100000` are numbers; `numbers_in_any_notation` makes such strings floats, so the four
  spellings are one value wherever they stand. Snakemake loads the workflow config itself
  (the same YAML 1.1 reading): the workflow passes it through the same function.
- A file that is missing, unreadable or not YAML is one InputFileError naming the file, and
  for a syntax error its line and column, never a parser traceback.
"""

from __future__ import annotations

import os
import re
from typing import Any

from granwaves.errors import InputFileError

# A number in exponent notation, as Python's float() and YAML 1.2 read it, e.g. 2e5, 1.0e5,
# .5E-3, -1e+5 (YAML 1.1 reads only those with a dot and a signed exponent as numbers).
_EXPONENT_NUMBER = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+")


def numbers_in_any_notation(value: Any) -> Any:
    """`value` with every string that spells a number in exponent notation made a float,
    through nested mappings and lists. Mappings and lists are changed in place (the workflow
    config is a dict Snakemake holds) and returned."""
    if isinstance(value, str):
        return float(value) if _EXPONENT_NUMBER.fullmatch(value.strip()) else value
    if isinstance(value, dict):
        for key, item in value.items():
            value[key] = numbers_in_any_notation(item)
    elif isinstance(value, list):
        value[:] = [numbers_in_any_notation(item) for item in value]
    return value


def parse_yaml(text: str, source: str) -> Any:
    """The YAML document `text` (from `source`, named in errors), numbers in any notation."""
    import yaml

    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = err.problem or err.context or "syntax error"
        raise InputFileError(f"{source}{where}: not valid YAML ({problem})") from None
    except yaml.YAMLError as err:
        raise InputFileError(f"{source}: not valid YAML ({err})") from None
    return numbers_in_any_notation(data)


def read_yaml(path: str | os.PathLike, what: str) -> Any:
    """The YAML file at `path`, numbers in any notation. what: the kind of file asked for
    ('run configuration'), named when the file is missing or not text."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file; allowed: a YAML {what}") from None
    except UnicodeDecodeError:
        raise InputFileError(f"{path}: not a text file; allowed: a YAML {what}") from None
    except OSError as err:
        raise InputFileError(f"{path}: cannot be read ({err.strerror}); allowed: a YAML "
                             f"{what}") from None
    return parse_yaml(text, str(path))
