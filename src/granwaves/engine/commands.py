"""`granwaves simulate CONFIG.yaml -o RUN.nc [--set key=value ...] [--overwrite]`: one run,
one file. Before the first step it refuses (one line) an output it cannot write, and an
existing run file unless --overwrite (the workflow's job never needs it: Snakemake removes a
job's outputs before the job, and leaves its checkpoint).

The checkpoint lives beside the output (RUN.nc.checkpoint.npz): rerunning the same command
after a kill resumes from it; it is removed once the run file is written. SIGINT (Ctrl-C)
and SIGTERM stop the run with one line saying what was kept and the command that resumes,
and exit status 128 + the signal number. Each attempt's first line is
`granwaves simulate: start CONFIG -> RUN.nc at TIME`, so a log appended to by restarts
tells its attempts apart (granwaves.progress reads them).
"""

from __future__ import annotations

import logging
import shlex
import signal
import sys
import time

from granwaves.io import checkpoint_path


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run the DEM cell and write one netCDF run file")
    p.add_argument("config", help="YAML run configuration (granwaves schema)")
    p.add_argument("-o", "--output", required=True, help="run file to write (netCDF); "
                   "checked before the run starts: its folder must be writable, and an "
                   "existing file is refused unless --overwrite")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run file (it is kept until the new one is "
                        "written)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter (value parsed as YAML); repeatable")
    p.add_argument("--progress-every", type=float, default=10.0, metavar="SECONDS",
                   help="seconds between progress lines on stderr (default 10)")
    p.set_defaults(func=_simulate)
    p = sub.add_parser("workflow-compile",
                       help="compile the engine's numba kernels into their cache with one tiny "
                            "run, so that the runs started next load them instead of each "
                            "compiling them")
    p.set_defaults(func=_compile)


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the run is so that it stops like Ctrl-C's KeyboardInterrupt."""


def _raise_terminated(signum, frame):
    raise _Terminated


def _simulate(args) -> int:
    from granwaves.config import load_yaml
    from granwaves.io import check_writable

    cfg = load_yaml(args.config, args.set)  # a bad config: one line, before the run starts
    check_writable(args.output, overwrite=args.overwrite)  # so is an output it cannot write
    signal.signal(signal.SIGTERM, _raise_terminated)
    print(f"granwaves simulate: start {args.config} -> {args.output} at "
          f"{time.strftime('%Y-%m-%d %H:%M:%S')}", file=sys.stderr, flush=True)
    try:
        from granwaves.engine.advance import BlowUpError
        from granwaves.engine.run import simulate
        from granwaves.io import write_netcdf

        logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s",
                            stream=sys.stderr)
        ckpt = checkpoint_path(args.output)
        try:
            ds = simulate(cfg, checkpoint=str(ckpt), progress=sys.stderr,
                          progress_every=args.progress_every)
        except BlowUpError as err:
            print(f"granwaves simulate: {err}", file=sys.stderr)
            return 3
        write_netcdf(ds, args.output)
        ckpt.unlink(missing_ok=True)
    except KeyboardInterrupt as stop:
        signum = signal.SIGTERM if isinstance(stop, _Terminated) else signal.SIGINT
        for sig in (signal.SIGINT, signal.SIGTERM):  # a second signal cannot cut the line
            signal.signal(sig, signal.SIG_IGN)
        print(_stopped_line(args, cfg, signum), file=sys.stderr, flush=True)
        return 128 + signum
    print(f"granwaves simulate: wrote {args.output}", file=sys.stderr)
    return 0


def _compile(args) -> int:
    from granwaves.engine.run import compile_kernels

    print(f"granwaves workflow-compile: engine kernels ready in {compile_kernels():.1f} s",
          file=sys.stderr)
    return 0


def _stopped_line(args, cfg, signum: signal.Signals) -> str:
    """One line: the signal, the checkpoint kept (its strain of the run's total) or none, and
    the command that resumes."""
    from granwaves.engine.checkpoint import load_checkpoint
    from granwaves.engine.schedule import make_schedule

    command = shlex.join(["granwaves", "simulate", args.config, "-o", args.output,
                          *[a for item in args.set for a in ("--set", item)],
                          *(["--overwrite"] if args.overwrite else [])])
    ckpt = checkpoint_path(args.output)
    state = load_checkpoint(ckpt, cfg.to_json())
    if state is None:
        return (f"granwaves simulate: interrupted by {signum.name}; no checkpoint kept, the "
                f"run starts over with: {command}")
    sched = make_schedule(cfg)
    return (f"granwaves simulate: interrupted by {signum.name}; kept {ckpt} at strain "
            f"{state.counters.step / sched.steps_per_strain:.2f} of "
            f"{sched.total_steps / sched.steps_per_strain:.2f} ({state.meta['phase']}); "
            f"resume with: {command}")
