"""A release people can cite: one version (pyproject.toml) in the package, the citation
file, the changelog and the git tag of the release; the citation file valid."""

from __future__ import annotations

import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest
import yaml

import granwaves

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
VERSION = PYPROJECT["version"]


def test_one_version_everywhere():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert granwaves.__version__ == VERSION, "reinstall (make install): stale metadata"
    assert str(citation["version"]) == VERSION
    assert f"## [{VERSION}]" in (ROOT / "CHANGELOG.md").read_text()
    assert PYPROJECT["license"] == citation["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")


def test_a_tagged_head_is_tagged_with_its_version():
    """Where HEAD carries a release tag (v*), it is v<version of pyproject.toml>, and the
    published datasets were made by that version."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    tags = subprocess.run(["git", "tag", "--points-at", "HEAD", "--list", "v*"], cwd=ROOT,
                          capture_output=True, text=True, check=True).stdout.split()
    if not tags:
        pytest.skip("HEAD carries no release tag")
    assert f"v{VERSION}" in tags
    import xarray as xr

    for path in sorted((ROOT / "results" / "datasets").glob("*.nc")):
        with xr.open_dataset(path) as ds:
            assert ds.attrs["granwaves_version"] == VERSION, path.name


def _cffconvert() -> str:
    """cffconvert lives in a venv of its own (`make cite-check` makes it): it pins
    jsonschema < 4, which the workflow's Snakemake cannot share."""
    for tool in (ROOT / ".venv-cffconvert" / "bin" / "cffconvert", shutil.which("cffconvert")):
        if tool and Path(tool).exists():
            return str(tool)
    pytest.skip("cffconvert not installed (make cite-check installs it in .venv-cffconvert)")


def test_citation_file_is_valid(tmp_path):
    tool = _cffconvert()
    ok = subprocess.run([tool, "--validate", "-i", str(ROOT / "CITATION.cff")],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    # and the check can fail: a citation file without its authors is refused
    broken = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    del broken["authors"]
    (tmp_path / "CITATION.cff").write_text(yaml.safe_dump(broken))
    assert subprocess.run([tool, "--validate", "-i", str(tmp_path / "CITATION.cff")],
                          capture_output=True).returncode != 0
