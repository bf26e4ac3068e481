"""The contract between the stages (granwaves.contract): docs/run-file.md is its rendering, a
real engine run file and the synthetic ones hold exactly its names and units, the datasets
built from them too, and the estimators keep one record each."""

import ast
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr
import yaml

from granwaves.analysis.spectra import SpontaneousSpectrum
from granwaves.analysis.summary import spontaneous_spectrum
from granwaves.cli import main
from granwaves.config import RunConfig
from granwaves.contract import catalogue, estimators, run_file, units
from granwaves.contract.build import build
from granwaves.contract.check import check
from granwaves.contract.render import render_markdown
from granwaves.engine.run import simulate
from granwaves.errors import ContractError
from granwaves.io import write_netcdf

ROOT = Path(__file__).resolve().parents[1]
REGENERATE = "granwaves contract --markdown > docs/run-file.md"
# A few hundred steps of a small cell (about 1200 at dt = t_c / 4), with one tone along each
# direction so that the forcing variables are not empty.
TINY = {"n_grains": 100, "gap_height": 10.0, "kn": 1.0e4, "dt_fraction": 0.25,
        "growth_strain": 1.0, "max_overlap": 0.3, "transient_strain": 0.2,
        "record_strain": 1.0, "samples_per_strain": 24.0, "checkpoint_every_strain": 0.0,
        "seed": 5,
        "forcing": [{"direction": "x", "amplitude": 0.1, "angular_frequency": 3.0},
                    {"direction": "z", "amplitude": 0.2, "angular_frequency": 5.0}]}
SYNTHETIC = {"n_grains": 200, "gap_height": 12.0, "kn": 1.0e4, "phi": 0.78,
             "record_strain": 100.0}


def test_docs_run_file_is_the_rendered_contract():
    page = (ROOT / "docs" / "run-file.md").read_text()
    assert page == render_markdown(), (
        f"docs/run-file.md differs from granwaves.contract; regenerate it: {REGENERATE}")


def test_cli_prints_the_rendering(capsys):
    assert main(["contract", "--markdown"]) == 0
    assert capsys.readouterr().out == render_markdown()


def test_import_pulls_in_neither_numba_nor_xarray():
    code = ("import sys, granwaves.contract.catalogue, granwaves.contract.render; "
            "print(sorted(m for m in ('numba', 'xarray') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


@pytest.fixture(scope="module")
def engine_run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("contract") / "run.nc"
    write_netcdf(simulate(RunConfig.from_dict(TINY), progress=None), path)
    with xr.open_dataset(path) as ds:
        return ds.load()


def test_engine_run_file_holds_exactly_the_contract(engine_run_file):
    assert check(engine_run_file, run_file.RUN_FILE) == []
    directions = engine_run_file["forcing_direction"]
    assert [run_file.DIRECTION_FLAGS[int(v)] for v in directions.values] == ["x", "z"]
    assert directions.attrs["flag_meanings"].split() == ["x", "z"]


@pytest.mark.parametrize("forcing", [[], [{"direction": "z", "amplitude": 0.05,
                                           "angular_frequency": 6.0}]])
def test_synthetic_run_files_hold_exactly_the_contract(forcing, tmp_path):
    write_netcdf(syn.run_dataset(RunConfig.from_dict({**SYNTHETIC, "forcing": forcing})),
                 tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert check(ds, run_file.RUN_FILE) == []


# bulk_forced.nc is forced.nc's spec built by the same reducer from the Lees-Edwards forced
# runs, which the synthetic study has none of: the "forced" case checks its spec
SYNTHETIC_DATASETS = [n for n in catalogue.DATASETS if n != "bulk_forced"]


@pytest.mark.parametrize("name", SYNTHETIC_DATASETS)
def test_datasets_hold_exactly_the_contract(name):
    datasets, root = syn.cached_datasets()
    assert check(datasets[name], catalogue.DATASETS[name]) == []
    with xr.open_dataset(Path(root) / "datasets" / f"{name}.nc") as written:
        assert check(written, catalogue.DATASETS[name]) == []


def test_every_file_of_the_synthetic_study_equals_its_spec():
    """Every run file, analysis file and dataset the synthetic study wrote (the workflow's
    files, made by the same functions) holds exactly its spec's names, dims, units and long
    names."""
    _, root = syn.cached_datasets()
    files = sorted(Path(root).rglob("*.nc"))
    seen = set()
    for path in files:
        study = path.relative_to(root).parts[0]  # spontaneous, forced or datasets
        with xr.open_dataset(path) as ds:
            cell = ", lees_edwards" if ds.attrs.get("cell") == "lees_edwards" else ""
            name = f"analysis.nc ({study}{cell})" if path.name == "analysis.nc" else path.name
            spec = catalogue.FILES[name]
            assert check(ds, spec) == [], path
        seen.add(spec.title)
    assert seen == {s.title for s in catalogue.FILES.values()}


def test_check_names_a_renamed_variable_wrong_units_and_a_stray_attribute():
    ds = syn.run_dataset(RunConfig.from_dict(SYNTHETIC)).rename({"bulk_stress_zz": "p_top"})
    ds["u_hat_z"].attrs["units"] = "m/s"
    ds.attrs["stray"] = 1
    problems = check(ds, run_file.RUN_FILE)
    assert "bulk_stress_zz: missing" in problems
    assert "p_top: not in the contract" in problems
    assert any(p.startswith("u_hat_z.units: 'm/s'") for p in problems)
    assert "attribute stray: not in the contract" in problems


def test_run_dataset_refuses_a_missing_or_an_undeclared_name():
    ds = syn.run_dataset(RunConfig.from_dict(SYNTHETIC))
    values = {n: ds[n].values for n in ds.variables}
    with pytest.raises(ContractError, match=r"missing \['bulk_stress_zz'\]"):
        build(run_file.RUN_FILE, {k: v for k, v in values.items() if k != "bulk_stress_zz"},
              ds.attrs)
    with pytest.raises(ContractError, match=r"not in the contract \['phi_bulk_2'\]"):
        build(run_file.RUN_FILE, values, {**ds.attrs, "phi_bulk_2": 0.7})


def test_each_estimator_is_one_record_across_its_vocabularies():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    enum = schema["properties"]["analysis"]["properties"]["omega_star_estimator"]["enum"]
    assert sorted(enum) == sorted(estimators.ESTIMATOR_NAMES)
    assert estimators.DEFAULT_ESTIMATOR in estimators.ESTIMATOR_NAMES
    fields = {f.name for f in dataclasses.fields(SpontaneousSpectrum)}
    assert {q.result_field for q in estimators.SPECTRUM_ESTIMATES} <= fields
    # what the analysis writes under each estimator's variable is its method's estimate
    spectrum = spontaneous_spectrum(syn.run_dataset(RunConfig.from_dict(
        {**SYNTHETIC, "record_strain": 600.0}), seed=1))
    for e in estimators.ESTIMATORS:
        assert spectrum.attrs[f"{e.variable}_estimator"] == e.method
        assert np.isfinite(spectrum.attrs[e.variable])
    for q in estimators.SPECTRUM_ESTIMATES:
        assert spectrum.attrs[f"{q.name}_unit"] == q.units


#: Source files allowed to write units or long names of their own: the continuum commands'
#: model curves (`granwaves continuum ...`, continuum.periodic's response: datasets for a
#: user in the model's units, rho = d = gamma_dot = 1, not exchanged by the stages).
OWN_UNITS = {"continuum/forced.py", "continuum/base_state.py", "continuum/periodic.py"}
#: The one place a unit expression may be spelled outside the specs: RunConfig's field
#: metadata, the run parameters' units (contract.run_file reads them).
RUN_PARAMETER_UNITS = "config.py"
_PLAIN = {units.DIMENSIONLESS, units.ANGLE, units.TEXT, units.PATH, units.LENGTH}


def unit_writers(src: Path) -> list[str]:
    """Where a source under `src` (but contract/ and OWN_UNITS) writes a literal `units` or
    `long_name` attribute (a dict entry, a long_name keyword, an attrs[...] assignment) or
    spells a unit expression of the vocabulary."""
    offenders = []
    for file in sorted(src.rglob("*.py")):
        rel = file.relative_to(src).as_posix()
        if rel.startswith("contract/") or rel in OWN_UNITS:
            continue
        for node in ast.walk(ast.parse(file.read_text())):
            names = []
            if isinstance(node, ast.Dict):
                names = [k.value for k, v in zip(node.keys, node.values, strict=True)
                         if isinstance(k, ast.Constant) and _literal(v)]
            elif isinstance(node, ast.keyword) and node.arg == "long_name":
                names = [node.arg]  # (units= is also matplotlib's)
            elif isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store) \
                    and isinstance(node.slice, ast.Constant):
                names = [node.slice.value]
            elif isinstance(node, ast.Constant) and rel != RUN_PARAMETER_UNITS \
                    and node.value in set(units.VOCABULARY) - _PLAIN:
                offenders.append(f"{rel}:{node.lineno}: unit {node.value!r}")
            offenders += [f"{rel}:{node.lineno}: writes {n!r}" for n in names
                          if n in ("units", "long_name")]
    return offenders


def _literal(node) -> bool:
    return isinstance(node, ast.Constant | ast.JoinedStr | ast.BinOp)


def test_no_long_name_or_unit_is_written_outside_the_specs():
    assert unit_writers(ROOT / "src" / "granwaves") == []


def test_the_scan_finds_a_long_name_a_unit_and_an_attrs_assignment(tmp_path):
    (tmp_path / "writer.py").write_text(
        'a = {"units": "1", "long_name": f"phi {1}"}\n'
        'b = dict(long_name="P")\n'
        'ds.attrs["units"] = unit\n'
        'c = "rho d^2 gamma_dot^2"\n'
        'd = {"units": UNITS}\n')
    assert sorted(p.split(": ", 1)[1] for p in unit_writers(tmp_path)) == [
        "unit 'rho d^2 gamma_dot^2'", "writes 'long_name'", "writes 'long_name'",
        "writes 'units'", "writes 'units'"]


def test_every_unit_is_one_of_the_vocabulary():
    """One unit expression per quantity: every entry of every spec, every run parameter and
    every spectrum estimate carries one of contract.units.VOCABULARY."""
    used = {e.units for spec in catalogue.FILES.values()
            for e in (*spec.variable_entries().values(), *spec.attribute_entries().values())}
    used |= set(run_file.PARAMETER_UNITS.values())
    used |= {q.units for q in estimators.SPECTRUM_ESTIMATES}
    assert used - set(units.VOCABULARY) == set()
    assert all(set(units.cf_attrs(u)) <= {"units", units.SCALE_ATTR} for u in used)
    # a 2D stress is a force per length: rho (mass per area) d^2 / time^2
    assert run_file.RUN_VARIABLES["pressure"].units == units.STRESS == "rho d^2 gamma_dot^2"
    assert catalogue.DATASETS["spontaneous"].variable_entries()["pressure"].units == units.STRESS
