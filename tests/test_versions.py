"""Results know their code (granwaves.versions, granwaves.pipeline.code_versions): the
source hash sees code and not comments or docstrings, and each kind of file is judged by
the version it records."""

from __future__ import annotations

import shutil
from pathlib import Path

import netCDF4
import pytest

from granwaves import versions
from granwaves.errors import StalePhysicsError
from granwaves.pipeline.code_versions import (
    check_runs,
    code_stamp,
    mixed_datasets,
    remake,
    stale_files,
    stale_runs,
)

PACKAGE = Path(versions.__file__).resolve().parent
SOURCE = '''"""A module."""


def f(x):
    """Twice x."""
    return 2 * x  # doubled
'''


def _hash(tmp_path: Path, text: str) -> str:
    pkg = tmp_path / "pkg"
    (pkg / "analysis").mkdir(parents=True, exist_ok=True)
    (pkg / "analysis" / "m.py").write_text(text)
    versions.code_hash.cache_clear()
    return versions.code_hash(("analysis",), pkg)


@pytest.mark.parametrize("edit, same", [
    (lambda s: s.replace("# doubled", "# twice"), True),
    (lambda s: s.replace('"""Twice x."""', '"""Two times x, [1]."""'), True),
    (lambda s: s.replace("\n\n\ndef", "\n\ndef"), True),
    (lambda s: s.replace("2 * x", "3 * x"), False),
    (lambda s: s + "\nY = 1\n", False),
])
def test_code_hash_sees_code_not_comments_or_docstrings(tmp_path, edit, same):
    assert (_hash(tmp_path, SOURCE) == _hash(tmp_path, edit(SOURCE))) == same


def test_reduction_hash_covers_the_analysis_and_a_new_file(tmp_path):
    pkg = tmp_path / "granwaves"
    shutil.copytree(PACKAGE, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    versions.code_hash.cache_clear()
    before = {s: versions.code_hash(s, pkg) for s in (versions.ANALYSIS_SOURCES,
                                                      versions.REDUCTION_SOURCES)}
    assert before[versions.ANALYSIS_SOURCES] == versions.analysis_code()
    (pkg / "analysis" / "new.py").write_text("X = 1\n")
    versions.code_hash.cache_clear()
    after = {s: versions.code_hash(s, pkg) for s in before}
    assert all(after[s] != before[s] for s in before)
    (pkg / "analysis" / "new.py").unlink()
    (pkg / "figures" / "fig1.py").write_text("X = 1\n")  # figures are rule inputs instead
    versions.code_hash.cache_clear()
    assert {s: versions.code_hash(s, pkg) for s in before} == before


def _nc(path: Path, **attrs) -> Path:
    with netCDF4.Dataset(path, "w") as nc:
        nc.setncatts(attrs)
    return path


def test_each_file_is_judged_by_the_version_it_records(tmp_path):
    current = _nc(tmp_path / "a.nc", engine_physics_version=versions.PHYSICS_VERSION)
    older = _nc(tmp_path / "b.nc", engine_physics_version=versions.PHYSICS_VERSION + 1)
    unrecorded = _nc(tmp_path / "c.nc")   # made before versions were recorded: version 1
    text = tmp_path / "d.nc"
    text.write_text("not netCDF")
    problems = stale_runs([current, older, unrecorded, text, tmp_path / "missing.nc"])
    assert problems == [
        f"{older}: physics version {versions.PHYSICS_VERSION + 1} on disk, "
        f"{versions.PHYSICS_VERSION} now",
        f"{text}: not a readable run file"]
    with pytest.raises(StalePhysicsError, match="another version of the engine's physics"):
        check_runs([older])
    check_runs([current, unrecorded])

    fresh = _nc(tmp_path / "an1.nc", analysis_code=versions.analysis_code())
    stale = _nc(tmp_path / "an2.nc", analysis_code="0123456789abcdef")
    bare = _nc(tmp_path / "an3.nc")
    ds_fresh = _nc(tmp_path / "ds1.nc", reduction_code=versions.reduction_code())
    ds_stale = _nc(tmp_path / "ds2.nc", reduction_code=versions.analysis_code())
    assert stale_files([fresh, stale, bare, text], "analysis") == [
        str(stale), str(bare), str(text)]
    assert stale_files([ds_fresh, ds_stale, tmp_path / "none.nc"], "reduction") == [
        str(ds_stale)]
    assert mixed_datasets([ds_fresh, tmp_path / "none.nc"]) == {}
    assert mixed_datasets([ds_fresh, ds_stale]) == {versions.reduction_code(): [str(ds_fresh)],
                                                    versions.analysis_code(): [str(ds_stale)]}


def test_a_stamp_older_than_every_stale_file_is_removed_else_kept(tmp_path):
    import os

    stamp = Path(code_stamp(str(tmp_path), "analysis"))
    assert stamp.name == f"analysis-{versions.analysis_code()}"
    stamp.parent.mkdir()
    stamp.touch()
    old, new = tmp_path / "old.nc", tmp_path / "new.nc"
    old.touch()
    new.touch()
    os.utime(old, (1.0, 1.0))          # older than the stamp: the stamp remakes it
    remake(stamp, [old])
    assert stamp.exists()
    os.utime(stamp, (2.0, 2.0))        # new.nc is newer than the stamp: only a new stamp will
    remake(stamp, [old, new])
    assert not stamp.exists()
    remake(stamp, [new])               # no stamp: its rule runs first anyway
