"""`granwaves analyse RUN.nc [-o analysis.nc]`: the analysis of one run (per_run.analyse_run),
printed, and written as the analysis file with -o. The workflow's analyse job is this command,
so a run analysed by hand and by the workflow gives the same numbers."""

from __future__ import annotations

import json

from granwaves.runfile import SPECTRUM_ESTIMATES


def register(sub) -> None:
    from granwaves.analysis.defaults import (
        DEFAULT_ESTIMATOR,
        DEFAULT_LOCKIN_BLOCKS,
        DEFAULT_SPECTRUM_BLOCKS,
        OMEGA_STAR_ESTIMATORS,
    )

    p = sub.add_parser("analyse", help="analyse one run file: steady state, and spectrum or "
                       "lock-in")
    p.add_argument("run", help="run file (netCDF, docs/run-file.md)")
    p.add_argument("-o", "--output", help="also write the analysis file (netCDF)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--estimator", default=DEFAULT_ESTIMATOR,
                   choices=list(OMEGA_STAR_ESTIMATORS),
                   help=f"the omega* of the study (default {DEFAULT_ESTIMATOR}; where it is "
                   "undefined for the run the next defined one stands in, named)")
    p.add_argument("--blocks", type=int, default=DEFAULT_SPECTRUM_BLOCKS, metavar="N",
                   help=f"blocks for the spectrum errors (default {DEFAULT_SPECTRUM_BLOCKS})")
    p.add_argument("--lockin-blocks", type=int, default=DEFAULT_LOCKIN_BLOCKS, metavar="N",
                   help=f"blocks for the lock-in errors (default {DEFAULT_LOCKIN_BLOCKS})")
    p.add_argument("--segment-periods", type=float, nargs="+", default=None, metavar="P",
                   help="Welch segment lengths in periods of omega*, tried in order until the "
                   "peak fits succeed (default 28, shortened to fit 4 segments in a block)")
    p.set_defaults(func=_analyse)


def _analyse(args) -> int:
    from granwaves.analysis.per_run import analyse_run, summarise
    from granwaves.io import read_netcdf, write_netcdf
    from granwaves.versions import ANALYSIS_ATTR, analysis_code

    run = read_netcdf(args.run, "run file (granwaves simulate, docs/run-file.md)")
    analysis = analyse_run(run, estimator=args.estimator, segment_periods=args.segment_periods,
                           n_blocks=args.blocks, n_blocks_lockin=args.lockin_blocks)
    summary = summarise(analysis)
    print(json.dumps(summary, indent=2, default=str) if args.json else format_summary(summary))
    if args.output:
        analysis.attrs["history"] = f"granwaves analyse {args.run}"
        analysis.attrs[ANALYSIS_ATTR] = analysis_code()
        write_netcdf(analysis, args.output)
    return 0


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
            lines.append(f"{key:<17} {s[key]:.5g}")
    for flag, bad, text in (("stationary", 0, "the run is NOT STATIONARY (first vs second half)"),
                            ("phi_target_missed", 1, "the measured bulk phi MISSED its target")):
        if s.get(flag) == bad:
            lines.append(f"WARNING: {text}")
    if "spectrum" in s:
        sp = s["spectrum"]
        rate = s["shear_rate_bulk"]
        lines.append(f"spectrum of {sp['signal']} (mode {sp['mode']}); omega in rad per code "
                     f"time and over the bulk shear rate gamma_dot = {rate:.4g} (gd)")
        stand_in = ("" if sp["omega_star_estimator"] == sp["omega_star_requested"] else
                    f", standing in for {sp['omega_star_requested']} (undefined here)")
        lines.append(f"  omega* by {sp['omega_star_estimator']}{stand_in}: "
                     f"{sp['omega_star_over_shear_rate_bulk']:.4g} +- "
                     f"{sp['omega_star_over_shear_rate_bulk_stderr']:.2g} gd")
        for prefix in (q.name for q in SPECTRUM_ESTIMATES):
            est = {k: sp[f"{prefix}_{k}"] for k in ("stderr", "ci_high", "confidence",
                                                     "n_blocks")}
            est["value"] = sp[prefix]
            ratio = "" if prefix.startswith("quality") else f"  ({sp[prefix] / rate:.4g} gd)"
            lines.append(f"  {prefix:<27} {_pm(est)}{ratio}")
        if sp["omega_star_autocorrelation_status"] != "ok":
            lines.append(f"  autocorrelation: {sp['omega_star_autocorrelation_status']}")
        if sp["spectrum_refusals"] != "none":
            lines.append(f"  segment lengths refused: {sp['spectrum_refusals']}")
        lines.append(f"  Welch: {sp['setting_welch_window']} window, nperseg "
                     f"{sp['setting_welch_nperseg']} ({sp['setting_welch_segment_duration']:.4g}"
                     f" time), resolution {sp['setting_frequency_resolution']:.4g}")
    if "lockin" in s:
        lines.append(f"lock-in ({s['lockin']['n_blocks']} blocks), |chi| per force density, "
                     "phase alpha of u = |chi| F sin(omega t + alpha)")
        for tone in s["lockin"]["tones"]:
            lines.append(f"  tone omega={tone['angular_frequency']:.5g} along "
                         f"{tone['direction']}, F={tone['forcing_density']:.4g}")
            for c in ("x", "z"):
                r = tone[c]
                lines.append(f"    u_hat_{c}: |chi| {r['chi_amplitude']:.4g} +- "
                             f"{r['chi_amplitude_stderr']:.2g}, alpha {r['phase']:+.3f} +- "
                             f"{r['phase_stderr']:.2g} rad")
    return "\n".join(lines)
