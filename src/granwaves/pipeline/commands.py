"""`granwaves workflow-*`: the subcommands the Snakemake rules call (rules stay thin). Each
wires files to a function of granwaves.pipeline or granwaves.datasets; the analyse job is
`granwaves analyse` itself (granwaves.analysis.commands).

    workflow-config    resolved run config (YAML) of one job; forced tones from the reference
    workflow-reduce    spontaneous | forced | rheology | signals | continuum | dispersion |
                       bulk | bulk_forced | g
    workflow-figure    Fig. 1, 2, 3, 4 or 5 from datasets (PDF + PNG)
    workflow-tables    rheology fit and run parameter tables for the report (CSV)
    workflow-compare   the study beside the paper's claims (Markdown)
    workflow-check     a finished workflow's datasets and figures exist and are finite
    workflow-estimate  CPU time of a workflow config, per run and per study, and wall time
                       (--dry-run-log: of the runs a dry run schedules, i.e. left to run)
    reproduction-check a reproduction's headline numbers beside the published ones
"""

from __future__ import annotations

import json
import sys

from granwaves.datasets.defaults import (
    DEFAULT_AMPLITUDE_BUDGET,
    DEFAULT_G_VALUES,
    DEFAULT_N_OMEGA,
    DEFAULT_OMEGA0_BUDGET,
    DEFAULT_OMEGA_RATIO_RANGE,
)
from granwaves.errors import DatasetError

FIGURE_NUMBERS = (1, 2, 3, 4, 5)


def register(sub) -> None:
    p = sub.add_parser("workflow-config", help="write the resolved config of one run")
    p.add_argument("--values", required=True, help="run parameters as JSON")
    p.add_argument("--forcing", help="forcing axes as JSON (forced runs)")
    p.add_argument("--reference", help="spontaneous reference run file (forced runs)")
    p.add_argument("--reference-analysis", help="its analysis file, whose omega* scales "
                   "omega_ratio (forced runs)")
    p.add_argument("--lockin-blocks", type=int, metavar="N",
                   help="the analysis' lock-in blocks (forced runs): a record too short for "
                   "a period of the lowest tone per block is refused before it is run")
    p.add_argument("-o", "--output", required=True, help="run config to write (YAML)")
    p.set_defaults(func=_config)

    p = sub.add_parser("workflow-reduce", help="assemble one dataset")
    p.add_argument("kind", choices=["spontaneous", "forced", "rheology", "signals",
                                    "continuum", "dispersion", "bulk", "bulk_forced", "g"],
                   help="the dataset to assemble")
    p.add_argument("--analyses", nargs="+", help="analysis files (spontaneous, forced, "
                   "dispersion: the wall cell's runs; bulk: the Lees-Edwards runs)")
    p.add_argument("--manifest", help="JSON list of {path, groups, point[, forcing]}, one per "
                   "analysis file (spontaneous, forced, dispersion, bulk)")
    p.add_argument("--spontaneous", help="spontaneous.nc")
    p.add_argument("--forced", help="forced.nc")
    p.add_argument("--bulk-forced", help="bulk_forced.nc: the Lees-Edwards forced runs (g)")
    p.add_argument("--bulk", help="bulk.nc: the Lees-Edwards spontaneous modes (g: g from "
                   "their damping)")
    p.add_argument("--rheology", help="rheology.nc")
    p.add_argument("--dispersion", help="dispersion.nc, whose base states the runs' carry (g)")
    p.add_argument("--reference", help="reference run file (signals)")
    p.add_argument("--reference-path", help="its path under results/runs/spontaneous")
    p.add_argument("--group", help="sweep group (rheology, signals; dispersion, bulk: the phi "
                   "scan)")
    p.add_argument("--g-values", type=float, nargs="+", default=list(DEFAULT_G_VALUES),
                   help="g of the model curves (continuum, dispersion, bulk)")
    p.add_argument("--fitted-g", help="the fitted g, a number or FILE.nc:VARIABLE (a scalar "
                   "variable, or one per phi with a phi_bulk coordinate, e.g. "
                   "continuum.nc:g_fitted), added to the model's g (dispersion)")
    p.add_argument("--runs", nargs="+", help="the run files of the analysis files, same "
                   "order: the model on their measured base states; '-' for a run without "
                   "one, whose base state --carried gives (dispersion)")
    p.add_argument("--carried", help="the published dataset that carries what run files "
                   "absent here give: the reference's snapshot and trace (signals, in place "
                   "of --reference), published runs' base states (dispersion)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="processes for the base-state solves (dispersion; default 1)")
    p.add_argument("--omega-ratio-min", type=float, default=DEFAULT_OMEGA_RATIO_RANGE[0],
                   help="lowest frequency of the model curves [pi c / H] (continuum)")
    p.add_argument("--omega-ratio-max", type=float, default=DEFAULT_OMEGA_RATIO_RANGE[1],
                   help="highest frequency of the model curves [pi c / H] (continuum)")
    p.add_argument("--n-omega", type=int, default=DEFAULT_N_OMEGA,
                   help="points along that axis (continuum)")
    p.add_argument("-o", "--output", required=True, help="dataset to write (netCDF)")
    p.set_defaults(func=_reduce)

    p = sub.add_parser("workflow-figure", help="draw Fig. 1, 2, 3, 4 or 5 from datasets")
    p.add_argument("number", type=int, choices=FIGURE_NUMBERS,
                   help="the figure number (1-3: the paper's; 4: the modes; 5: the bulk "
                   "without walls)")
    p.add_argument("--datasets", nargs="+", required=True, help="netCDF datasets it reads")
    p.add_argument("--dpi", type=int, default=150,
                   help="resolution of the PNG [dots per inch] (default 150)")
    p.add_argument("--fig3-phi", type=float, default=0.78,
                   help="Fig. 3: the volume fraction whose forced runs it draws (default 0.78)")
    p.add_argument("--pdf", required=True, help="PDF file to write")
    p.add_argument("--png", required=True, help="PNG file to write")
    p.set_defaults(func=_figure)

    p = sub.add_parser("workflow-tables", help="rheology fit and run parameter tables (CSV)")
    p.add_argument("--rheology", required=True, help="rheology.nc")
    p.add_argument("--analyses", nargs="+", required=True, help="analysis files of all runs")
    p.add_argument("--runs-root", required=True, help="folder the run paths are relative to")
    p.add_argument("--fit-csv", required=True, help="table of the rheology fit to write")
    p.add_argument("--runs-csv", required=True, help="table of every run's parameters to write")
    p.set_defaults(func=_tables)

    p = sub.add_parser("workflow-compare", help="the study beside the paper's claims "
                       "(Markdown tables from the datasets)")
    for name in ("spontaneous", "rheology", "forced", "continuum"):
        p.add_argument(f"--{name}", required=True, help=f"{name}.nc")
    p.add_argument("--dispersion", help="dispersion.nc (the modes' Q in the kappa_n "
                   "convergence; without it, those rows are left out)")
    p.add_argument("--bulk", help="bulk.nc (the Lees-Edwards cell's section; without it, "
                   "and without --g, that section is left out)")
    p.add_argument("--g", help="g.nc (the bulk's g from the damping and the forced response)")
    p.add_argument("--rheology-group", required=True, help="sweep group of the phi scan")
    p.add_argument("--variants-group", required=True, help="sweep group of Fig. 1c")
    p.add_argument("--reference-run", required=True,
                   help="run path of the Fig. 1 reference run (under results/runs/spontaneous)")
    p.add_argument("--omega0-budget", type=float, default=DEFAULT_OMEGA0_BUDGET,
                   help="target relative error of the pooled omega_0 per condition")
    p.add_argument("--amplitude-budget", type=float, default=DEFAULT_AMPLITUDE_BUDGET,
                   help="target relative error of |chi_z| per forced series")
    p.add_argument("-o", "--output", required=True, help="comparison.md")
    p.set_defaults(func=_compare)

    p = sub.add_parser("workflow-check", help="the datasets and figures of a "
                       "finished workflow exist and hold finite numbers")
    p.add_argument("results", nargs="?", default="results",
                   help="the workflow's results folder (default results)")
    p.set_defaults(func=_check)

    p = sub.add_parser("reproduction-check", help="a reproduction's headline numbers beside "
                       "the published study's, with combined errors and a verdict per number "
                       "(docs/results.md); exit status 1 if any differs")
    p.add_argument("published", help="results root of the published study (results)")
    p.add_argument("reproduction", help="results root of the reproduction (reproduction)")
    p.add_argument("-o", "--output", help="also write the table here (Markdown)")
    p.set_defaults(func=_reproduction_check)

    p = sub.add_parser("workflow-estimate",
                       help="CPU time of a workflow config, per run and in all, and the wall "
                       "time with -j JOBS")
    p.add_argument("config", help="workflow YAML (config/config.yaml)")
    p.add_argument("-j", "--jobs", type=int, default=2,
                   help="runs at a time, one core each, as snakemake -j (default 2)")
    p.add_argument("--summary", action="store_true",
                   help="only the lines per study and in all (no line per run)")
    p.add_argument("--dry-run-log", metavar="FILE",
                   help="price only the runs a Snakemake dry run of CONFIG schedules (its "
                   "output, `snakemake --dry-run --printshellcmds`; - for stdin): what is "
                   "left to run; its job table is printed first (make plan)")
    p.set_defaults(func=_estimate)


def _open(path):
    from granwaves.datasets.cf import open_dataset

    return open_dataset(path)


def _config(args) -> int:
    import yaml

    from granwaves.io import atomic_path
    from granwaves.pipeline.resolve import forced_run_config

    values = json.loads(args.values)
    if args.forcing:
        ref, analysis = _open(args.reference), _open(args.reference_analysis)
        if "omega_star" not in analysis.attrs:
            raise DatasetError(f"{args.reference_analysis}: no omega_star; allowed: the "
                               "analysis file of a spontaneous run (granwaves analyse)")
        omega_star = float(analysis.attrs["omega_star"])
        used, asked = (analysis.attrs[k] for k in ("omega_star_estimator",
                                                   "omega_star_requested"))
        if used != asked:
            print(f"{args.output}: the reference's omega* by {used} ({asked} is undefined "
                  "for it: see its analysis file)", file=sys.stderr)
        cfg = forced_run_config(values, json.loads(args.forcing),
                                pressure=float(ref.attrs["pressure"]),
                                number_density=float(ref.attrs["number_density"]),
                                cell_length=float(ref.attrs["cell_length"]),
                                omega_star=omega_star, lockin_blocks=args.lockin_blocks)
    else:
        from granwaves.config import RunConfig

        cfg = RunConfig.from_dict(values)
    with atomic_path(args.output) as tmp:
        tmp.write_text(yaml.safe_dump(cfg.to_dict(), sort_keys=True))
    print(f"{args.output}: time step {cfg.time_step:.4g}, {len(cfg.forcing)} tone(s)",
          file=sys.stderr)
    return 0


def _needs(args, *names) -> None:
    """DatasetError naming the options this kind of workflow-reduce needs and lacks."""
    flags = {n: "--" + n.replace("_", "-") for n in names}
    missing = [flags[n] for n in names if getattr(args, n) is None]
    if missing:
        raise DatasetError(f"workflow-reduce {args.kind}: {missing} missing; allowed: "
                           f"{', '.join(flags.values())} all given")


def _reduce(args) -> int:
    from granwaves.datasets import (
        bulk,
        bulk_viscosity,
        dispersion,
        model,
        rheology_fit,
        runs,
        signals,
    )
    from granwaves.io import write_netcdf

    if args.kind in ("spontaneous", "forced"):
        _needs(args, "analyses", "manifest")
        reduce = runs.reduce_spontaneous if args.kind == "spontaneous" else runs.reduce_forced
        ds = reduce(args.analyses, json.loads(args.manifest))
    elif args.kind == "bulk_forced":
        _needs(args, "analyses", "manifest")
        ds = runs.reduce_forced(args.analyses, json.loads(args.manifest), lees_edwards=True)
    elif args.kind == "rheology":
        _needs(args, "spontaneous", "group")
        ds = rheology_fit.reduce_rheology(_open(args.spontaneous), args.group)
    elif args.kind == "dispersion":
        _needs(args, "analyses", "manifest", "rheology")
        ds = dispersion.reduce_dispersion(args.analyses, json.loads(args.manifest),
                                          _open(args.rheology), args.g_values, args.fitted_g,
                                          args.group or "", args.runs,
                                          workers=max(1, args.workers),
                                          carried=_open(args.carried) if args.carried
                                          else None)
    elif args.kind == "bulk":
        _needs(args, "analyses", "manifest", "rheology")
        ds = bulk.reduce_bulk(args.analyses, json.loads(args.manifest), _open(args.rheology),
                              args.g_values, args.group or "")
    elif args.kind == "g":
        _needs(args, "forced", "rheology", "dispersion")
        ds = bulk_viscosity.reduce_g(_open(args.forced), _open(args.rheology),
                                     _open(args.dispersion),
                                     _open(args.bulk_forced) if args.bulk_forced else None,
                                     _open(args.bulk) if args.bulk else None)
    elif args.kind == "signals":
        _needs(args, "reference_path", "spontaneous", "group")
        if (args.reference is None) == (args.carried is None):
            raise DatasetError("workflow-reduce signals: --reference and --carried; allowed: "
                               "exactly one of them")
        reference = (signals.run_reference(_open(args.reference)) if args.reference else
                     signals.carried_reference(_open(args.carried), args.reference_path))
        ds = signals.reduce_signals(reference, args.reference_path, _open(args.spontaneous),
                                    args.group)
    else:
        _needs(args, "rheology", "spontaneous", "forced")
        ds = model.reduce_continuum(_open(args.rheology), _open(args.spontaneous),
                                    _open(args.forced), args.g_values,
                                    (args.omega_ratio_min, args.omega_ratio_max),
                                    args.n_omega)
    write_netcdf(ds, args.output)
    return 0


def _figure(args) -> int:
    import importlib
    from pathlib import Path

    module = importlib.import_module(f"granwaves.figures.fig{args.number}")
    datasets = {Path(p).stem: _open(p) for p in args.datasets}
    module.draw(datasets, pdf=args.pdf, png=args.png, dpi=args.dpi, phi=args.fig3_phi)
    return 0


def _estimate(args) -> int:
    from granwaves.pipeline.resolve import cost_lines, cpu_seconds, plan
    from granwaves.pipeline.workflow_config import naming_file, read_workflow_config

    with naming_file(args.config):
        config = read_workflow_config(args.config)
        runs = plan(config)
    if args.dry_run_log:
        runs = _left_to_run(args.dry_run_log, config, runs)
    if not args.summary:
        print(f"{'run':<64} {'CPU-hours':>9}")
        for run in runs:
            print(f"{run.study + '/' + run.path:<64} {cpu_seconds(run.config) / 3600:9.3f}")
    print("\n".join(cost_lines(runs, args.jobs)))
    return 0


def _left_to_run(log: str, config, runs):
    """The planned runs that the dry run in the file `log` (- : stdin) schedules, after its
    job table and a line saying how many of the plan they are."""
    from granwaves.errors import PlanError
    from granwaves.pipeline.dry_run import read_dry_run
    from granwaves.pipeline.resolve import results_root

    text = sys.stdin.read() if log == "-" else open(log, encoding="utf-8").read()
    dry = read_dry_run(text, results_root(config))
    left = [r for r in runs if f"{r.study}/{r.path}" in dry.keys]
    unplanned = sorted(dry.keys - {f"{r.study}/{r.path}" for r in left})
    if unplanned:
        raise PlanError([f"the dry run simulates {unplanned[0]}, which the config does not "
                         "plan; allowed: a dry run of the same config"])
    print("\n".join([*dry.notes, dry.job_table or "Snakemake: nothing to be done"]))
    print(f"left to run: {len(left)} of the {len(runs)} planned runs (Snakemake needs none "
          "of the others)")
    return left


def _reproduction_check(args) -> int:
    from granwaves.datasets.reproduction import compare_studies, load_study, render
    from granwaves.io import atomic_path

    published, reproduced = load_study(args.published), load_study(args.reproduction)
    if not any(ds is not None for ds in reproduced.values()):
        raise DatasetError(f"{args.reproduction}/datasets: no dataset; allowed: the results "
                           "root of a finished study (make reproduce)")
    rows = compare_studies(published, reproduced)
    text = render(rows, args.published, args.reproduction, published, reproduced)
    print(text, end="")
    if args.output:
        with atomic_path(args.output) as tmp:
            tmp.write_text(text)
    return 1 if any(r.differs for r in rows) else 0


#: runs.csv's columns of each run's stationarity (the replica policy's verdict).
VERDICT_COLUMNS = ("stationarity_passed", "stationarity_failures")


def _tables(args) -> int:
    from pathlib import Path

    from granwaves.contract.replicas import run_verdict

    rh = _open(args.rheology)
    rows = [("parameter", "value", "stderr", "long_name")]
    for name in [v for v in rh.data_vars if rh[v].ndim == 0 and not v.endswith("_stderr")]:
        err = rh.get(f"{name}_stderr")
        rows.append((name, f"{float(rh[name]):.6g}",
                     "" if err is None else f"{float(err):.3g}", rh[name].attrs["long_name"]))
    _write_csv(rows, args.fit_csv)
    configs = []
    for file in args.analyses:
        run = Path(file).parent.relative_to(args.runs_root).as_posix()
        analysis = _open(file)
        passed, failures = run_verdict(analysis.attrs)
        configs.append({"run": run, **json.loads(analysis.attrs["config_json"]),
                        **dict(zip(VERDICT_COLUMNS, (int(passed), failures), strict=True))})
    keys = ["run", *VERDICT_COLUMNS] + sorted({k for c in configs for k in c}
                                              - {"run", *VERDICT_COLUMNS})
    _write_csv([keys] + [[c.get(k, "") for k in keys] for c in configs], args.runs_csv)
    return 0


def _compare(args) -> int:
    from granwaves.datasets.compare import write_comparison

    datasets = [_open(f) for f in (args.spontaneous, args.rheology, args.forced,
                                   args.continuum)]
    dispersion = _open(args.dispersion) if args.dispersion else None
    write_comparison(datasets, args.output, args.rheology_group, args.variants_group,
                     args.reference_run, dispersion=dispersion,
                     bulk=_open(args.bulk) if args.bulk else None,
                     g=_open(args.g) if args.g else None,
                     omega0_budget=args.omega0_budget,
                     amplitude_budget=args.amplitude_budget)
    return 0


def _write_csv(rows, path) -> None:
    import csv
    import io

    from granwaves.io import atomic_path

    buffer = io.StringIO()
    csv.writer(buffer).writerows(rows)
    with atomic_path(path) as tmp:
        tmp.write_text(buffer.getvalue())


def _check(args) -> int:
    from pathlib import Path

    import numpy as np

    from granwaves.datasets.cf import DATASET_KEYS, OPTIONAL_DATASETS

    root, problems = Path(args.results), []
    # a study without Lees-Edwards runs has no bulk.nc and no Fig. 5
    absent = {n for n in OPTIONAL_DATASETS if not (root / "datasets" / f"{n}.nc").exists()}
    for name, keys in DATASET_KEYS.items():
        file = root / "datasets" / f"{name}.nc"
        if name in absent:
            continue
        if not file.exists():
            problems.append(f"{file}: missing")
            continue
        ds = _open(file)
        for key in keys:
            values = np.asarray(ds[key].values, dtype=float) if key in ds else np.array([])
            if not np.isfinite(values).any():
                problems.append(f"{file}: {key} holds no finite number")
        print(f"{file}: " + ", ".join(f"{k} {np.nanmean(ds[k].values):.4g}" for k in keys
                                      if k in ds))
    for n in [n for n in FIGURE_NUMBERS if n not in {OPTIONAL_DATASETS[a] for a in absent}]:
        for ext in ("pdf", "png"):
            fig = root / "figures" / f"fig{n}.{ext}"
            if not fig.exists() or fig.stat().st_size == 0:
                problems.append(f"{fig}: missing or empty")
    for p in problems:
        print(f"granwaves workflow-check: {p}", file=sys.stderr)
    return 1 if problems else 0
