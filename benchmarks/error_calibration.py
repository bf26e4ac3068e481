"""Do the within-run errors predict the scatter and cover at their rates? The table of
docs/analysis.md, "Errors", on synthetic records built like the study's runs.

    nice -n 19 python benchmarks/error_calibration.py [--trials 1000] [--seed 1] [--blocks 8]

For each condition of analysis.calibration.CONDITIONS (phi 0.78 and 0.74: their sampling,
record, omega_0 and Q) and each estimator (omega_0, Q, FWHM, the ACF's omega*, the Gaussian
centre and FWHM, P, mu, phi_bulk; |chi| and phase of three forced tones once), prints a
markdown row: truth, bias, observed scatter, predicted (rms reported) error, their ratio,
the 68 % and 95 % coverage of the Student-t intervals around the truth, and around the
ensemble mean. About 1 minute per 1000 trials and condition on one core.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from granwaves.analysis.calibration import CONDITIONS, calibrate

HEADER = ("| condition | estimator | truth | bias | observed sd | predicted sd (rms, median) | "
          "ratio | dof | "
          "68 % | 95 % | 68 % (mean) | 95 % (mean) | trials |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000, help="records per condition")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--blocks", type=int, default=8, help="the spectrum's jackknife groups")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    start = time.perf_counter()
    print(HEADER)
    for i, name in enumerate(CONDITIONS):
        parts = ("spectrum", "means", "forced") if i == 0 else ("spectrum", "means")
        for r in calibrate(name, args.trials, rng, args.blocks, parts):
            label = "phi 0.78 (forced)" if r.name.startswith(("|chi|", "phase")) else name
            print(f"| {label} | {r.name} | {r.truth:.4g} | {100 * r.bias:+.1f} % | "
                  f"{r.observed_sd:.3g} | {r.predicted_sd:.3g}, {r.median_predicted_sd:.3g} | "
                  f"{r.predicted_sd / r.observed_sd:.2f} | {r.dof} | {r.coverage_68:.2f} | "
                  f"{r.coverage_95:.2f} | {r.coverage_68_mean:.2f} | {r.coverage_95_mean:.2f} "
                  f"| {r.n_trials} |")
    print(f"\n{args.trials} trials per condition, seed {args.seed}, {args.blocks} jackknife "
          f"groups: {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
