"""Do the within-run errors predict the scatter and cover at their rates? The table of
docs/analysis.md, "Errors", on synthetic records built like the study's runs.

    nice -n 19 python benchmarks/error_calibration.py [--trials 1000] [--seed 1] [--blocks 8]
    nice -n 19 python benchmarks/error_calibration.py --block-fits [--trials 300]

For each condition of analysis.calibration.CONDITIONS (phi 0.78 and 0.74: their sampling,
record, omega_0 and Q) and each estimator (omega_0, Q, FWHM, the ACF's omega*, the Gaussian
centre and FWHM, P, mu, phi_bulk; |chi| and phase of three forced tones once), prints a
markdown row: truth, bias, observed scatter, predicted (rms reported) error, their ratio,
the 68 % and 95 % coverage of the Student-t intervals around the truth, and around the
ensemble mean. About 1 minute per 1000 trials and condition on one core.

--block-fits: the design not taken, at phi 0.78: the oscillator fitted on each of 2 or 8
consecutive blocks (the longest Welch segments of which a block holds 4), the bias of the
block fits' mean and median against the truth.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from granwaves.analysis.calibration import CONDITIONS, calibrate
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import fit_oscillator_peak, welch_psd
from granwaves.analysis.synthetic import damped_oscillator_noise

HEADER = ("| condition | estimator | truth | bias | observed sd | predicted sd (rms, median) | "
          "ratio | dof | "
          "68 % | 95 % | 68 % (mean) | 95 % (mean) | trials |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def block_fits(trials: int, rng) -> None:
    c = CONDITIONS["phi 0.78"]
    dt, n, w0, q = c["dt"], c["n_time"], c["omega0"], c["quality"]
    print("| blocks | segment [periods] | omega_0 bias (mean, median) | Q bias (mean, median) "
          "| sd of a block's omega_0 | failed fits |\n|---|---|---|---|---|---|")
    for n_blocks in (2, 8):
        length = n // n_blocks
        nperseg = 2 * length // 5
        omega0, quality, failed = [], [], 0
        for _ in range(trials):
            x = damped_oscillator_noise(rng, n, dt, w0, q)
            for b in range(n_blocks):
                omega, psd = welch_psd(x[b * length:(b + 1) * length], dt, nperseg)
                try:
                    fit = fit_oscillator_peak(omega, psd, w0, w0 / q)
                except AnalysisError:
                    failed += 1
                    continue
                omega0.append(fit.omega0)
                quality.append(fit.quality)
        omega0, quality = np.array(omega0) / w0 - 1, np.array(quality) / q - 1
        print(f"| {n_blocks} | {nperseg * dt * w0 / (2 * np.pi):.1f} | "
              f"{100 * omega0.mean():+.1f} %, {100 * np.median(omega0):+.1f} % | "
              f"{100 * quality.mean():+.3g} %, {100 * np.median(quality):+.1f} % | "
              f"{100 * omega0.std():.1f} % | {failed} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000, help="records per condition")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--blocks", type=int, default=8, help="the spectrum's jackknife groups")
    ap.add_argument("--block-fits", action="store_true",
                    help="the bias of per-block peak fits instead (phi 0.78)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.block_fits:
        block_fits(args.trials, rng)
        return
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
