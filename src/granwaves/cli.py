"""`granwaves` command line: each subpackage registers its own subcommands.

A module listed in COMMAND_MODULES provides `register(subparsers)`, which adds its
subcommands with `set_defaults(func=...)`; `func(args)` returns the exit status.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = (
    "granwaves.continuum.commands",
    "granwaves.config_cli",
    "granwaves.engine.commands",
    "granwaves.analysis.commands",
    "granwaves.pipeline.commands",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="granwaves", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from granwaves.config import ConfigError

    try:
        return int(args.func(args) or 0)
    except ConfigError as err:
        print(f"granwaves {args.command}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
