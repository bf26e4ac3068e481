"""`granwaves analyse RUN.nc [-o analysis.nc] [--config CONFIG]`: the analysis of one run
(per_run.analyse_run), printed, and written as the analysis file with -o. The workflow's
analyse job is this command with the options of its config's `analysis` section
(defaults.CONFIG_OPTIONS); `--config` reads the same section, so a run analysed by hand with
the study's config gives the workflow's numbers. Options given on the command line override
the config's; options set by neither take the package's defaults (analysis/defaults.py)."""

from __future__ import annotations

import argparse
import json
import math
import shlex

from granwaves.contract.estimators import SPECTRUM_ESTIMATES
from granwaves.errors import InputFileError

# argparse destination -> the name of its default in analysis/defaults.py (None: analyse_run's
# own); a config's analysis section may set each of them (defaults.CONFIG_OPTIONS).
_DEFAULTS = {"estimator": "DEFAULT_ESTIMATOR", "blocks": "DEFAULT_SPECTRUM_BLOCKS",
             "lockin_blocks": "DEFAULT_LOCKIN_BLOCKS", "segment_periods": None}


def register(sub) -> None:
    p = sub.add_parser("analyse", help="analyse one run file: steady state, and spectrum or "
                       "lock-in")
    p.add_argument("run", help="run file (netCDF, docs/run-file.md)")
    p.add_argument("-o", "--output", help="also write the analysis file (netCDF)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--config", metavar="CONFIG",
                   help="a workflow config (e.g. config/config.yaml): its `analysis` section "
                   "sets the options below, as the workflow's analyse job passes them, so "
                   "the numbers are the workflow's; an option given here overrides it")
    _add_options(p)
    p.set_defaults(func=_analyse)


def _add_options(p: argparse.ArgumentParser) -> None:
    """The analysis options, each defaulting to None (unset: the config's, else the
    package's default named in its help)."""
    from granwaves.analysis.defaults import (
        DEFAULT_ESTIMATOR,
        DEFAULT_LOCKIN_BLOCKS,
        DEFAULT_SPECTRUM_BLOCKS,
        OMEGA_STAR_ESTIMATORS,
    )

    p.add_argument("--estimator", choices=list(OMEGA_STAR_ESTIMATORS),
                   help=f"the omega* estimator (default {DEFAULT_ESTIMATOR}; a study's is its "
                   "config's analysis.omega_star_estimator, read with --config; where it is "
                   "undefined for the run the next defined one stands in, named)")
    p.add_argument("--blocks", type=int, metavar="N",
                   help=f"jackknife groups for the spectrum errors (default "
                        f"{DEFAULT_SPECTRUM_BLOCKS})")
    p.add_argument("--lockin-blocks", type=int, metavar="N",
                   help=f"blocks for the lock-in errors (default {DEFAULT_LOCKIN_BLOCKS})")
    p.add_argument("--segment-periods", type=float, nargs="+", metavar="P",
                   help="Welch segment lengths in periods of omega*, tried in order until the "
                   "peak fits succeed (default 28, shortened to fit 4 segments in a block)")


class _ConfigOptionParser(argparse.ArgumentParser):
    """Parses the options a config's analysis section gives; a bad one raises
    InputFileError naming the file and the key instead of exiting."""

    def __init__(self, path: str):
        super().__init__(prog=path, add_help=False)
        _add_options(self)

    def error(self, message):
        from granwaves.analysis.defaults import CONFIG_OPTIONS

        for key, flag in CONFIG_OPTIONS.items():
            message = message.replace(f"argument {flag}", f"analysis.{key}")
        raise InputFileError(f"{self.prog}: {message}; allowed: the values of "
                             "docs/workflow.md (\"The config\", analysis)")


def config_option_words(path: str) -> list[str]:
    """The `granwaves analyse` options of the workflow config at `path` (its `analysis`
    section through defaults.CONFIG_OPTIONS, as the workflow passes them), e.g.
    ['--estimator', 'damped_oscillator', '--blocks', '2']."""
    from granwaves.analysis.defaults import CONFIG_OPTIONS
    from granwaves.yamlfile import read_yaml

    config = read_yaml(path, "workflow configuration (config/config.yaml)")
    if not isinstance(config, dict) or "studies" not in config:
        raise InputFileError(f"{path}: not a workflow configuration; allowed: a mapping with "
                             "studies and an optional analysis section (config/config.yaml)")
    section = config.get("analysis") or {}
    unknown = sorted(set(section) - set(CONFIG_OPTIONS)) if isinstance(section, dict) else []
    if not isinstance(section, dict) or unknown:
        raise InputFileError(f"{path}: analysis: {unknown or section!r} not allowed; allowed: "
                             f"a mapping of {list(CONFIG_OPTIONS)}")
    return [word for key, flag in CONFIG_OPTIONS.items() if key in section
            for word in _option(flag, section[key])]


def _option(flag: str, value) -> list[str]:
    """['--flag', value...] (a list is several words), as the workflow's rules spell them."""
    return [flag, *(str(v) for v in (value if isinstance(value, list) else [value]))]


def _options(args) -> tuple[dict, list[str], str]:
    """(analyse_run's keyword arguments, the options as words, where they came from): the
    command line's, else the config's, else the package's defaults."""
    from granwaves.analysis import defaults

    given = {dest: getattr(args, dest) for dest in _DEFAULTS}
    source = "the command line's, then the package's defaults; a study's: --config its " \
        "config, e.g. config/config.yaml"
    if args.config:
        from_config = vars(_ConfigOptionParser(args.config).parse_args(
            config_option_words(args.config)))
        given = {dest: from_config[dest] if value is None else value
                 for dest, value in given.items()}
        source = f"the command line's, then {args.config}'s analysis, then the package's " \
            "defaults"
    chosen = {dest: getattr(defaults, name) if given[dest] is None and name else given[dest]
              for dest, name in _DEFAULTS.items()}
    words = [word for dest, value in chosen.items() if value is not None
             for word in _option("--" + dest.replace("_", "-"), value)]
    kwargs = {"estimator": chosen["estimator"], "segment_periods": chosen["segment_periods"],
              "n_blocks": chosen["blocks"], "n_blocks_lockin": chosen["lockin_blocks"]}
    return kwargs, words, source


def _analyse(args) -> int:
    from granwaves.analysis.per_run import analyse_run, summarise
    from granwaves.io import read_netcdf, write_netcdf
    from granwaves.versions import ANALYSIS_ATTR, analysis_code

    kwargs, words, source = _options(args)
    run = read_netcdf(args.run, "run file (granwaves simulate, docs/run-file.md)")
    analysis = analyse_run(run, **kwargs)
    summary = summarise(analysis)
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
    else:
        print(f"options           {shlex.join(words)} ({source})")
        print(format_summary(summary))
    if args.output:
        analysis.attrs["history"] = shlex.join(["granwaves", "analyse", args.run, *words])
        analysis.attrs[ANALYSIS_ATTR] = analysis_code()
        write_netcdf(analysis, args.output)
    return 0


OMEGA_UNIT = "rad per code time"
OVER_BULK = "/gamma_dot_bulk"  # a frequency divided by the bulk shear rate
# What the run scalars printed beside the spectrum are (docs/run-file.md).
SCALAR_NOTES = {"shear_rate_bulk": " per code time (measured in the central half of the gap: "
                                   f"{OVER_BULK} is over it)",
                "shear_rate_nominal": " per code time (V/H)"}


def _pm(est: dict, fmt: str = ".4g") -> str:
    half = est["ci_high"] - est["value"]
    return (f"{est['value']:{fmt}} +- {est['stderr']:{fmt}} (stderr; {est['confidence']:.0%} "
            f"+- {half:{fmt}}, {est['n_blocks']} blocks)")


def format_summary(s: dict) -> str:
    """Human-readable lines of per_run.summarise's dict."""
    lines = [f"P (wall mean)     {_pm(s['pressure'])}",
             f"mu = tau / P      {_pm(s['mu'])}"]
    for key in ("inertial_number", "kappa_n", "phi_bulk", "phi_global", "shear_rate_bulk",
                "shear_rate_nominal", "number_density"):
        if key in s:
            lines.append(f"{key:<17} {s[key]:.5g}{SCALAR_NOTES.get(key, '')}")
    for flag, bad, text in (("stationary", 0, "the run is NOT STATIONARY (first vs second half)"),
                            ("phi_target_missed", 1, "the measured bulk phi MISSED its target")):
        if s.get(flag) == bad:
            lines.append(f"WARNING: {text}")
    rate = s.get("shear_rate_bulk", math.nan)
    if "spectrum" in s:
        sp = s["spectrum"]
        lines.append(f"spectrum of {sp['signal']} (mode {sp['mode']}); omega in {OMEGA_UNIT}; "
                     f"{OVER_BULK}: divided by the bulk shear rate (measured) {rate:.4g}, as "
                     "the datasets give it")
        stand_in = ("" if sp["omega_star_estimator"] == sp["omega_star_requested"] else
                    f", standing in for {sp['omega_star_requested']} (undefined here)")
        lines.append(f"  omega* by {sp['omega_star_estimator']}{stand_in}: omega*{OVER_BULK} "
                     f"{sp['omega_star_over_shear_rate_bulk']:.4g} +- "
                     f"{sp['omega_star_over_shear_rate_bulk_stderr']:.2g}")
        for prefix in (q.name for q in SPECTRUM_ESTIMATES):
            est = {k: sp[f"{prefix}_{k}"] for k in ("stderr", "ci_high", "confidence",
                                                     "n_blocks")}
            est["value"] = sp[prefix]
            ratio = ("" if prefix.startswith("quality") else
                     f"  ({OVER_BULK} {sp[prefix] / rate:.4g})")
            lines.append(f"  {prefix:<27} {_pm(est)}{ratio}")
        if sp["omega_star_autocorrelation_status"] != "ok":
            lines.append(f"  autocorrelation: {sp['omega_star_autocorrelation_status']}")
        if sp["spectrum_refusals"] != "none":
            lines.append(f"  segment lengths refused: {sp['spectrum_refusals']}")
        lines.append(f"  Welch: {sp['setting_welch_window']} window, nperseg "
                     f"{sp['setting_welch_nperseg']} ({sp['setting_welch_segment_duration']:.4g}"
                     f" code time), resolution {sp['setting_frequency_resolution']:.4g} "
                     f"{OMEGA_UNIT}")
    if "lockin" in s:
        lines.append(f"lock-in ({s['lockin']['n_blocks']} blocks), |chi| per force density, "
                     "phase alpha of u = |chi| F sin(omega t + alpha)")
        for tone in s["lockin"]["tones"]:
            omega = tone["angular_frequency"]
            lines.append(f"  tone omega={omega:.5g} {OMEGA_UNIT} ({OVER_BULK} "
                         f"{omega / rate:.4g}) along "
                         f"{tone['direction']}, F={tone['forcing_density']:.4g}")
            for c in ("x", "z"):
                r = tone[c]
                lines.append(f"    u_hat_{c}: |chi| {r['chi_amplitude']:.4g} +- "
                             f"{r['chi_amplitude_stderr']:.2g}, alpha {r['phase']:+.3f} +- "
                             f"{r['phase_stderr']:.2g} rad")
    return "\n".join(lines)
