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
from granwaves.pipeline import code_versions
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
    return versions.code_hash(("analysis/m.py",), pkg)


@pytest.mark.parametrize("edit, same", [
    (lambda s: s.replace("# doubled", "# twice"), True),
    (lambda s: s.replace('"""Twice x."""', '"""Two times x, [1]."""'), True),
    (lambda s: s.replace("\n\n\ndef", "\n\ndef"), True),
    (lambda s: s.replace("2 * x", "3 * x"), False),
    (lambda s: s + "\nY = 1\n", False),
])
def test_code_hash_sees_code_not_comments_or_docstrings(tmp_path, edit, same):
    assert (_hash(tmp_path, SOURCE) == _hash(tmp_path, edit(SOURCE))) == same


@pytest.fixture(scope="module")
def package_copy(tmp_path_factory):
    pkg = tmp_path_factory.mktemp("src") / "granwaves"
    shutil.copytree(PACKAGE, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return pkg


def _stage_code(stage: str, pkg: Path) -> str:
    versions.code_hash.cache_clear()
    return versions.stage_code(stage, pkg)


@pytest.mark.parametrize("stage", sorted(versions.STAGE_ENTRIES))
def test_a_stamp_changes_with_every_module_its_stage_imports_and_no_other(package_copy,
                                                                          stage):
    """Each module the stage imports is edited in turn (a line of code appended) in a copy
    of the package, and then every other module at once: the stage's stamp changes with
    each of the first and not with the others."""
    before = _stage_code(stage, package_copy)
    assert before == versions.stage_code(stage)   # the copy hashes as the package
    imported = set(versions.stage_sources(stage, package_copy))
    files = {f.relative_to(package_copy).as_posix(): f for f in package_copy.rglob("*.py")}
    texts = {name: f.read_text() for name, f in files.items()}
    changed = set()
    for name in sorted(imported):
        files[name].write_text(texts[name] + "\n_STAMP_PROBE = 1\n")
        try:
            changed |= {name} if _stage_code(stage, package_copy) != before else set()
        finally:
            files[name].write_text(texts[name])
    assert changed == imported
    others = set(files) - imported
    try:
        for name in others:
            files[name].write_text(texts[name] + "\n_STAMP_PROBE = 1\n")
        assert _stage_code(stage, package_copy) == before
    finally:
        for name in others:
            files[name].write_text(texts[name])
    # anchors read off the imports by hand: what each stage must and must not see
    must = {"analysis": {"analysis/per_run.py", "analysis/stationarity.py", "contract/run_file.py",
                         "config.py"},
            "reduction": {"datasets/runs.py", "datasets/conditions.py", "points.py",
                          "config.py", "analysis/pooling.py", "continuum/modes.py"}}[stage]
    must_not = {"engine/integrate.py", "figures/fig1.py", "progress.py", "cli.py"}
    if stage == "analysis":  # a dataset's spec changes no analysis file (published
        # analyses stand in for their runs: a new dataset field must not re-simulate them)
        must_not |= {"contract/catalogue.py", "contract/bulk.py", "contract/spontaneous.py",
                     "contract/common.py", "datasets/runs.py"}
    assert must <= changed and not must_not & changed and must_not <= others


def test_a_new_import_brings_its_module_into_the_stamp(package_copy):
    conditions = package_copy / "datasets" / "conditions.py"
    text = conditions.read_text()
    before = _stage_code("reduction", package_copy)
    assert "figures/fig4.py" not in versions.stage_sources("reduction", package_copy)
    conditions.write_text(text.replace("import numpy as np\n",
                                       "import numpy as np\n\nimport granwaves.figures.fig4\n"))
    try:
        assert "figures/fig4.py" in versions.stage_sources("reduction", package_copy)
        assert _stage_code("reduction", package_copy) != before
    finally:
        conditions.write_text(text)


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


def test_an_older_code_declared_equivalent_is_current_for_that_code_only(tmp_path,
                                                                         monkeypatch):
    """EQUIVALENT_CODES: files of an older code the current one is declared to make alike
    are current, and stop being so once the code changes again."""
    older = _nc(tmp_path / "an1.nc", analysis_code="0123456789abcdef")
    other = _nc(tmp_path / "an2.nc", analysis_code="fedcba9876543210")
    now = versions.analysis_code()
    monkeypatch.setattr(code_versions, "EQUIVALENT_CODES",
                        {"analysis": {now: frozenset({"0123456789abcdef"})}})
    assert stale_files([older, other], "analysis") == [str(other)]
    assert stale_files([older], "reduction") == [str(older)]   # another kind: no entry
    monkeypatch.setattr(code_versions, "EQUIVALENT_CODES",
                        {"analysis": {"0000000000000000": frozenset({"0123456789abcdef"})}})
    assert stale_files([older], "analysis") == [str(older)]   # an entry for another code


def test_the_declared_equivalences_name_the_current_code_or_are_spent():
    """Every entry is for a real stage; a spent one (its code changed since) is harmless
    but dead: the test names it, to be removed."""
    current = {kind: fn() for kind, (_, fn) in code_versions.CODE_KINDS.items()}
    for kind, entries in code_versions.EQUIVALENT_CODES.items():
        assert kind in current
        spent = [code for code in entries if code != current[kind]]
        assert not spent, (f"EQUIVALENT_CODES[{kind!r}]: entries for codes no longer "
                           f"current {spent}; remove them")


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
