"""Coverage of the g fits on synthetic forced responses made by the base-state model at a known
g (docs/continuum.md, "g in the wall cell"): the wall-cell fit (continuum.g_wall, amplitude
fixed and free) against the uniform fit with its frequency and reactive scales
(continuum.g_fit), on the same series, for layers that lower mode 1 by about 10, 15 and 20 %.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/g_fit_coverage.py [--trials 400]
        [--uniform-trials 200] [--g 2.0]

The series: the study's four three-tone series (0.4-2.35 omega_0 of the layered state), three
replicas (36 tones), 5 % amplitude and 0.05 rad phase errors (forced.nc's at phi 0.78), at the
published rheology (rheology.nc), phi 0.78, H = 40 d. About 1 s per uniform trial.
"""

import argparse
import math

import numpy as np

from granwaves.continuum import g_fit, g_wall
from granwaves.continuum.rheology_law import Rheology

LAW = Rheology(phi_c=0.8170038, a=0.4171196, b=0.3352903, mu_c=0.2844087, delta_mu=0.6275113)
PHI, GAP = 0.78, 40.0
RATIOS = np.array([0.4, 0.97, 1.61, 0.55, 1.09, 1.83, 0.7, 1.21, 2.07, 0.84, 1.35, 2.35])
REL_ERR, PHASE_ERR = 0.05, 0.05
DEPTHS = (0.034, 0.057, 0.083)  # mode 1 lowered by about 10, 15, 20 % (printed)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=400)
    p.add_argument("--uniform-trials", type=int, default=200)
    p.add_argument("--g", type=float, default=2.0)
    args = p.parse_args()
    law = LAW.replace(g=args.g)
    flat = g_wall.mode1_omega0(law, g_wall.layered_state(law, PHI, GAP, 0.0))
    for depth in DEPTHS:
        base = g_wall.layered_state(law, PHI, GAP, depth)
        omega0 = g_wall.mode1_omega0(law, base)
        omega = np.tile(RATIOS * omega0, 3)
        model = g_wall.wall_cell_model(law, [base], [omega], g_wall.Choice())
        table = g_fit.inverse_response(law, PHI, GAP, (0.99 * omega.min() / 2.0,
                                                       1.01 * omega.max() / 0.5))
        rng = np.random.default_rng(2026)
        rows = {"wall, A fixed": [], "wall, A free": [], "uniform, s and B": [],
                "uniform, no rescaling": []}
        for trial in range(args.trials):
            chi = model(args.g)
            amp = np.abs(chi) * np.exp(rng.normal(0, REL_ERR, chi.size))
            phase = np.angle(chi) + rng.normal(0, PHASE_ERR, chi.size)
            data = (amp, REL_ERR * amp, phase, np.full(chi.size, PHASE_ERR))
            fits = {"wall, A fixed": g_wall.fit_g_wall(model, *data),
                    "wall, A free": g_wall.fit_g_wall(model, *data, "free")}
            if trial < args.uniform_trials:
                fits["uniform, s and B"] = g_fit.fit_g(table, omega, *data)
                fits["uniform, no rescaling"] = g_fit.fit_g(table, omega, *data,
                                                            rescale=False)
            for name, fit in fits.items():
                rows[name].append((fit.g, *fit.interval_95, fit.goodness.chi2_per_dof,
                                   getattr(fit, "frequency_scale", math.nan),
                                   getattr(fit, "reactive_scale", math.nan)))
        print(f"depth {depth}: mode 1 lowered by {1 - omega0 / flat:.1%} "
              f"({omega0:.3f} against {flat:.3f} gamma_dot), g = {args.g:g}")
        for name, values in rows.items():
            v = np.array(values)
            cover = np.mean((v[:, 1] <= args.g) & (args.g <= v[:, 2]))
            err = math.sqrt(cover * (1 - cover) / len(v))
            print(f"  {name:22s} {len(v):4d} trials: 95 % coverage {cover:.3f} +- {err:.3f}, "
                  f"mean g {v[:, 0].mean():.3f} (sd {v[:, 0].std():.3f}), median chi2/dof "
                  f"{np.median(v[:, 3]):.2f}, s {np.nanmedian(v[:, 4]):.3f}, "
                  f"B {np.nanmedian(v[:, 5]):.3f}")


if __name__ == "__main__":
    main()
