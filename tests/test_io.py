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


def _git(cwd, *args):
    import subprocess

    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


def _repository(root, project_name: str, package_dir: str):
    """A committed git repository at root whose pyproject names `project_name`, with a
    granwaves package folder at package_dir and a tracked output under results/."""
    package = root / package_dir
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (root / "pyproject.toml").write_text(f'[project]\nname = "{project_name}"\n')
    (root / "results").mkdir()
    (root / "results" / "fig1.png").write_text("pixels")
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "c")
    return package


def test_git_commit_is_the_checkouts_own_and_dirty_only_when_its_code_changes(tmp_path):
    """A granwaves checkout records its HEAD; an output regenerated or removed (Snakemake
    removes a job's outputs before it runs) leaves it clean; an edit of the code marks it."""
    import subprocess

    from granwaves.io import git_commit

    package = _repository(tmp_path, "granwaves", "src/granwaves")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, check=True,
                          capture_output=True, text=True).stdout.strip()
    assert git_commit(package) == head
    (tmp_path / "results" / "fig1.png").unlink()
    assert git_commit(package) == head
    (package / "__init__.py").write_text("# edited\n")
    assert git_commit(package) == head + "-dirty"


@pytest.mark.parametrize("project, package_dir", [
    ("someone-elses-project", "src/granwaves"),              # another project's repository
    ("granwaves", ".venv/lib/site-packages/granwaves"),       # granwaves installed inside one
])
def test_an_installed_copy_inside_another_repository_records_no_commit(tmp_path, project,
                                                                      package_dir):
    from granwaves.io import git_commit

    assert git_commit(_repository(tmp_path, project, package_dir)) == "unknown"


def test_outside_any_repository_the_commit_is_unknown(tmp_path):
    from granwaves.io import git_commit

    package = tmp_path / "granwaves"
    package.mkdir()
    assert git_commit(package) == "unknown"
