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


def check_writable(path: str | os.PathLike, overwrite: bool = False) -> None:
    """Refuse an output before any work is spent on it (OutputFileError, naming the file):
    a folder, an existing file unless `overwrite`, or a file whose folder cannot be made or
    written (tried as atomic_path writes: a temporary file beside it, removed at once)."""
    from granwaves.errors import OutputFileError

    path = Path(path)
    if path.is_dir():
        raise OutputFileError(f"{path}: is a folder; allowed: a file to write")
    if path.exists() and not overwrite:
        raise OutputFileError(f"{path}: exists; allowed: a new file, or --overwrite to "
                              "replace it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as err:
        raise OutputFileError(f"{path}: cannot be written ({err.strerror}); allowed: a file "
                              "in a folder you can write") from None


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


_PACKAGE = Path(__file__).resolve().parent
#: The paths of a checkout whose changes make its outputs' code differ from its commit: the
#: package, the workflow and the configs. Outputs (results/, tracked or not) are not among
#: them, so a workflow regenerating tracked outputs (whose files Snakemake removes before a
#: job) does not mark its own commit "-dirty"; nor does an edit of the docs or the tests.
CODE_PATHS = ("src", "workflow", "Snakefile", "config", "pyproject.toml")


def _git(args: list[str], cwd: Path) -> str:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=10, check=True).stdout.strip()


def _is_granwaves_checkout(top: Path, package: Path) -> bool:
    """Whether the git work tree `top` is granwaves' own and `package` its source: its
    pyproject.toml names the project granwaves and the package is its src/granwaves (an
    installed copy inside another project's git repository is neither)."""
    import tomllib

    try:
        with open(top / "pyproject.toml", "rb") as fh:
            name = tomllib.load(fh).get("project", {}).get("name")
    except (OSError, tomllib.TOMLDecodeError):
        return False
    return name == "granwaves" and package == top / "src" / "granwaves"


def git_commit(package: Path = _PACKAGE) -> str:
    """The commit of the granwaves checkout the package runs from, with '-dirty' where its
    code (CODE_PATHS) differs from it; 'unknown' where the package is not the source of a
    granwaves checkout (installed, even inside another git repository: the version says what
    ran). package: the granwaves package folder (this one)."""
    try:
        top = Path(_git(["rev-parse", "--show-toplevel"], package)).resolve()
        if not _is_granwaves_checkout(top, package.resolve()):
            return "unknown"
        head = _git(["rev-parse", "HEAD"], top)
        dirty = _git(["status", "--porcelain", "--untracked-files=no", "--", *CODE_PATHS],
                     top)
        return head + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_attrs() -> dict[str, str]:
    """Attributes every output carries: package version, git commit, creation time (UTC).

    `created` is the only attribute that differs between two identical runs.
    """
    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return {"granwaves_version": granwaves.__version__, "git_commit": git_commit(),
            "created": now, "Conventions": "CF-1.10"}
