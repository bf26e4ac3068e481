"""`granwaves` command line: each subpackage registers its own subcommands.

A module listed in COMMAND_MODULES provides `register(subparsers)`, which adds its
subcommands with `set_defaults(func=...)`; `func(args)` returns the exit status. Input a
command refuses raises a granwaves.errors.GranwavesError: `main` prints it on one line,
`granwaves <command>: <message>`, and exits with status 2.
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
    "granwaves.progress",
)
REFUSED = 2   # exit status of refused input (argparse's own usage errors exit 2 as well)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="granwaves", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from granwaves.errors import GranwavesError

    try:
        return int(args.func(args) or 0)
    except GranwavesError as err:
        print(f"granwaves {args.command}: {err.one_line()}", file=sys.stderr)
        return REFUSED


if __name__ == "__main__":
    sys.exit(main())
