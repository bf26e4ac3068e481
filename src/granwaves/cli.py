"""`granwaves` command line: each subpackage registers its own subcommands.

A module listed in COMMAND_MODULES provides `register(subparsers)`, which adds its
subcommands with `set_defaults(func=...)`; `func(args)` returns the exit status. The
`workflow-*` commands (those the Snakemake rules run) are callable like any other but listed
apart, after the user's commands. Input a command refuses raises a
granwaves.errors.GranwavesError: `main` prints it on one line,
`granwaves <command>: <message>`, and exits with status 2; Ctrl-C ends a command with one
line as well (status 130).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import textwrap

import granwaves

# The user's commands first (in this order in the help), then the workflow's.
COMMAND_MODULES = (
    "granwaves.engine.commands",
    "granwaves.analysis.commands",
    "granwaves.config_cli",
    "granwaves.continuum.commands",
    "granwaves.pipeline.commands",
    "granwaves.progress",
)
WORKFLOW_PREFIX = "workflow-"
HELP_WIDTH = 88
REFUSED = 2   # exit status of refused input (argparse's own usage errors exit 2 as well)
INTERRUPTED = 128 + 2   # exit status after SIGINT, as a shell reports it
DESCRIPTION = (
    "Simulate a 2D dense granular shear flow (a DEM Couette cell), measure its spontaneous "
    "and forced density waves, and compare them with the compressible continuum model of "
    "Trulsson, Bouzid, Claudin and Andreotti, 'Dynamical compressibility of dense granular "
    "shear flows'. The paper's whole study is one command: `make reproduce` (Snakemake, "
    "docs/workflow.md); `granwaves simulate` and `granwaves analyse` run one cell by hand.")


class _Commands:
    """The subparsers as a module's `register` sees them: a workflow-* command gets no line
    of its own in the main help; its one-line help is kept for the list printed apart."""

    def __init__(self, sub):
        self.sub = sub
        self.workflow: dict[str, str] = {}

    def add_parser(self, name: str, **kwargs) -> argparse.ArgumentParser:
        if name.startswith(WORKFLOW_PREFIX):
            self.workflow[name] = kwargs.pop("help", "")
            kwargs.setdefault("description", self.workflow[name])
        return self.sub.add_parser(name, **kwargs)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="granwaves",
                                     description=textwrap.fill(DESCRIPTION, HELP_WIDTH),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version",
                        version=f"granwaves {granwaves.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                title="commands")
    commands = _Commands(sub)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(commands)
    width = max(map(len, commands.workflow)) + 4
    listing = [textwrap.fill(text, HELP_WIDTH, initial_indent=f"  {name:<{width - 2}}",
                             subsequent_indent=" " * width)
               for name, text in commands.workflow.items()]
    parser.epilog = "\n".join([
        textwrap.fill("workflow commands, run by the Snakemake workflow's rules "
                      "(workflow-estimate and workflow-progress are for you too):", HELP_WIDTH),
        *listing])
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from granwaves.errors import GranwavesError

    try:
        return int(args.func(args) or 0)
    except GranwavesError as err:
        print(f"granwaves {args.command}: {err.one_line()}", file=sys.stderr)
        return REFUSED
    except KeyboardInterrupt:
        # Ctrl-C (or Snakemake stopping a job) is no crash: one line, no traceback.
        # (`simulate` catches it itself, to say what checkpoint it kept.)
        print(f"granwaves {args.command}: interrupted; rerun the same command to redo it",
              file=sys.stderr)
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
