"""Atomic writes: a complete file under its final name or none, with the usual permissions."""

import os
import stat

import pytest

from granwaves.io import atomic_path, provenance_attrs


def test_success_renames_into_place_with_umask_mode(tmp_path):
    target = tmp_path / "sub" / "out.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp != target
        tmp.write_text("done")
        assert not target.exists()
    assert target.read_text() == "done"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask
    assert list(target.parent.iterdir()) == [target]


def test_failure_leaves_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("previous")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed while writing")
    assert target.read_text() == "previous"
    assert list(tmp_path.iterdir()) == [target]


def test_provenance_names_version_commit_and_time():
    attrs = provenance_attrs()
    assert {"granwaves_version", "git_commit", "created", "Conventions"} <= set(attrs)
