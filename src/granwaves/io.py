"""Files: atomic writes, provenance attributes shared by every output, where a run's
checkpoint lies.

Every file is written to a temporary name in the same folder, fsynced, then renamed, so
that a reader (or Snakemake) sees either the complete file or none.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

import granwaves


def checkpoint_path(output: str | os.PathLike) -> Path:
    """Where `granwaves simulate` keeps the checkpoint of the run file `output` (beside it:
    RUN.nc.checkpoint.npz); the workflow looks for it when it builds the DAG."""
    output = Path(output)
    return output.with_name(output.name + ".checkpoint.npz")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success fsync it and rename it to `path`.

    On any exception the temporary file is removed and `path` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual mode
        os.replace(tmp, path)
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    finally:
        tmp.unlink(missing_ok=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_netcdf(dataset, path: str | os.PathLike) -> None:
    """Write an xarray Dataset to netCDF4 atomically."""
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4")


def read_netcdf(path: str | os.PathLike, what: str = "netCDF file"):
    """The xarray Dataset in the netCDF file `path`, loaded into memory; InputFileError naming
    the file if it is missing or not netCDF (xarray's own message for a file no engine reads
    suggests installing IO backends, which would not help). what: the file asked for."""
    import xarray as xr

    from granwaves.errors import InputFileError

    if not Path(path).is_file():
        raise InputFileError(f"{path}: no such file; allowed: a {what}")
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except ValueError:  # no engine recognises the file
        raise InputFileError(f"{path}: not a netCDF file; allowed: a {what}") from None
    except OSError as err:  # an engine recognised it but cannot read it (e.g. truncated)
        raise InputFileError(f"{path}: not a readable netCDF file ({err}); allowed: a "
                             f"{what}") from None


def git_commit() -> str:
    """The commit of the source tree granwaves runs from ('unknown' outside a git checkout)."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=here, capture_output=True, text=True, timeout=10).stdout
        return out + ("-dirty" if dirty.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_attrs() -> dict[str, str]:
    """Attributes every output carries: package version, git commit, creation time (UTC).

    `created` is the only attribute that differs between two identical runs.
    """
    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return {"granwaves_version": granwaves.__version__, "git_commit": git_commit(),
            "created": now, "Conventions": "CF-1.10"}
