"""`granwaves simulate CONFIG.yaml -o RUN.nc [--set key=value ...]`: one run, one file.

The checkpoint lives beside the output (RUN.nc.checkpoint.npz): rerunning the same command
after a kill resumes from it; it is removed once the run file is written.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run the DEM cell and write one netCDF run file")
    p.add_argument("config", help="YAML run configuration (granwaves schema)")
    p.add_argument("-o", "--output", required=True, help="run file to write (netCDF)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter (value parsed as YAML); repeatable")
    p.add_argument("--progress-every", type=float, default=10.0, metavar="SECONDS",
                   help="seconds between progress lines on stderr (default 10)")
    p.set_defaults(func=_simulate)


def checkpoint_path(output: str | Path) -> Path:
    output = Path(output)
    return output.with_name(output.name + ".checkpoint.npz")


def _simulate(args) -> int:
    from granwaves.config import load_yaml
    from granwaves.engine.advance import BlowUpError
    from granwaves.engine.run import simulate
    from granwaves.io import write_netcdf

    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s",
                        stream=sys.stderr)
    cfg = load_yaml(args.config, args.set)
    ckpt = checkpoint_path(args.output)
    try:
        ds = simulate(cfg, checkpoint=str(ckpt), progress=sys.stderr,
                      progress_every=args.progress_every)
    except BlowUpError as err:
        print(f"granwaves simulate: {err}", file=sys.stderr)
        return 3
    write_netcdf(ds, args.output)
    ckpt.unlink(missing_ok=True)
    print(f"granwaves simulate: wrote {args.output}", file=sys.stderr)
    return 0
