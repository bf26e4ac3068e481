"""The continuum model's commands, each writing one netCDF file.

    granwaves resonance --preset trulsson2012 --phi 0.78 --gap 40 --g 2 0 --out res.nc
    granwaves resonance --phi-c 0.82 --a 0.4 --b 0.3 --mu-c 0.3 --delta-mu 0.5 --phi 0.78 ...
    granwaves resonance-frequency --preset trulsson2012 --gap 40 --distance 0.01 0.1 --out f.nc

`resonance`: dims (g, omega), amplitude_z, phase_z, amplitude_x, phase_x (forced.py).
`resonance-frequency`: dims (phi,), standing_wave_frequency (pi c / H) and
zero_phase_frequency, the no-free-parameter line of Fig. 2a.
"""

from __future__ import annotations

import numpy as np

PRESETS = {"trulsson2012": "TRULSSON_2012_2D"}
LAW_KEYS = ("phi_c", "a", "b", "mu_c", "delta_mu")


def _law_arguments(p) -> None:
    p.add_argument("--preset", choices=sorted(PRESETS), help="start from a comparison rheology "
                   "(the paper's 2D values; mu_c = 0.28 is a test value, not the paper's)")
    for key in LAW_KEYS:
        p.add_argument(f"--{key.replace('_', '-')}", dest=key, type=float,
                       help=f"rheology parameter {key} (overrides the preset)")
    p.add_argument("--gap", type=float, required=True, help="H: gap between the walls [d]")
    p.add_argument("--resolution", type=int, default=None, help="Chebyshev degree (default "
                   "granwaves.continuum.forced.DEFAULT_RESOLUTION)")
    p.add_argument("--out", required=True, help="output netCDF path")


def register(sub) -> None:
    p = sub.add_parser("resonance", help="continuum-model resonance curves (amplitude and "
                       "phase of u_hat_x, u_hat_z vs omega) to netCDF")
    _law_arguments(p)
    p.add_argument("--g", type=float, nargs="+", default=None,
                   help="bulk viscosity g, one or several (default: the preset's)")
    p.add_argument("--phi", type=float, required=True, help="base volume fraction (< phi_c)")
    p.add_argument("--omega-min", type=float, help="lowest omega [gamma_dot] (default 0.2 "
                   "times the standing-wave frequency pi c / H)")
    p.add_argument("--omega-max", type=float, help="highest omega [gamma_dot] (default 3 pi "
                   "c / H)")
    p.add_argument("--n-omega", type=int, default=200, help="number of log-spaced omegas")
    p.add_argument("--direction", choices=["z", "x"], default="z", help="forcing direction")
    p.set_defaults(func=_resonance)
    p = sub.add_parser("resonance-frequency", help="continuum-model resonance frequency of the "
                       "mode sin(pi z/H) vs phi (pi c / H and the g-free phase-zero frequency)")
    _law_arguments(p)
    p.add_argument("--distance", type=float, nargs=2, required=True, metavar=("MIN", "MAX"),
                   help="range of phi_c - phi (log-spaced)")
    p.add_argument("--n-phi", type=int, default=30, help="number of volume fractions")
    p.set_defaults(func=_resonance_frequency)


def _rheology(args, need_g: bool = True):
    from granwaves.continuum import rheology_law
    from granwaves.continuum.rheology_law import ModelInputError, Rheology

    values = {}
    if args.preset:
        values = dict(vars(getattr(rheology_law, PRESETS[args.preset])))
    values.update({k: getattr(args, k) for k in LAW_KEYS if getattr(args, k) is not None})
    missing = [k for k in LAW_KEYS if k not in values]
    if missing:
        raise ModelInputError([f"--{k.replace('_', '-')}: missing; allowed: a number, or "
                               f"--preset {sorted(PRESETS)}" for k in missing])
    base = Rheology(**{k: values[k] for k in LAW_KEYS}, g=values.get("g", 0.0))
    if not need_g:
        return base
    gs = args.g if args.g is not None else ([base.g] if args.preset else None)
    if not gs:
        raise ModelInputError(["--g: missing; allowed: one or more numbers >= 0"])
    return [base.replace(g=g) for g in gs]


def _resonance(args) -> int:
    import xarray as xr

    from granwaves.continuum import forced
    from granwaves.continuum.rheology_law import require
    from granwaves.io import write_netcdf

    laws = _rheology(args)
    require("--n-omega", args.n_omega, "an integer >= 2", args.n_omega >= 2)
    omega0 = forced.standing_wave_frequency(laws[0], args.phi, args.gap)
    lo = args.omega_min if args.omega_min is not None else 0.2 * omega0
    hi = args.omega_max if args.omega_max is not None else 3.0 * omega0
    require("--omega-min", lo, f"0 < omega_min < omega_max = {hi!r}", 0.0 < lo < hi)
    omega = np.geomspace(lo, hi, args.n_omega)
    resolution = args.resolution or forced.DEFAULT_RESOLUTION
    curves = [forced.resonance_curves(law, args.phi, args.gap, omega, args.direction,
                                      resolution) for law in laws]
    ds = xr.concat(curves, dim="g", combine_attrs="override")
    ds.attrs["convergence_relative_change"] = max(
        c.attrs["convergence_relative_change"] for c in curves)
    ds.attrs["convergence_relative_change_coarse"] = max(
        c.attrs["convergence_relative_change_coarse"] for c in curves)
    write_netcdf(ds, args.out)
    print(f"wrote {args.out}: g = {[float(g) for g in ds.g.values]}, {omega.size} omegas in "
          f"[{lo:.4g}, {hi:.4g}] gamma_dot (pi c / H = {omega0:.4g}), converged to "
          f"{ds.attrs['convergence_relative_change']:.2g}")
    return 0


def _resonance_frequency(args) -> int:
    from granwaves.continuum import forced
    from granwaves.continuum.rheology_law import require
    from granwaves.io import write_netcdf

    law = _rheology(args, need_g=False)
    lo, hi = args.distance
    require("--distance", args.distance, f"0 < MIN < MAX < phi_c = {law.phi_c!r}",
            0.0 < lo < hi < law.phi_c)
    require("--n-phi", args.n_phi, "an integer >= 1", args.n_phi >= 1)
    phis = law.phi_c - np.geomspace(hi, lo, args.n_phi)
    ds = forced.frequency_prediction(law, phis, args.gap,
                                     args.resolution or forced.DEFAULT_RESOLUTION)
    write_netcdf(ds, args.out)
    print(f"wrote {args.out}: {phis.size} volume fractions, phi_c - phi in [{lo:.3g}, {hi:.3g}]")
    return 0
