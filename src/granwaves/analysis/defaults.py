"""The per-run analysis' defaults and the omega* estimators' names, without numpy (this
module imports only the pure-Python contract, granwaves.contract), so that the command line
and the workflow's DAG read them cheaply.

`granwaves analyse`, the workflow's analyse job (config `analysis`) and per_run.analyse_run
all default to these.
"""

from granwaves.contract.estimators import DEFAULT_ESTIMATOR, ESTIMATORS

# The omega* estimators by name (config analysis.omega_star_estimator) -> the attribute of
# the analysis file that holds each one's value (all three are always kept).
OMEGA_STAR_ESTIMATORS = {e.name: e.variable for e in ESTIMATORS}
# DEFAULT_ESTIMATOR (the contract's) is the omega* of a config that names none.
__all__ = ["DEFAULT_ESTIMATOR", "OMEGA_STAR_ESTIMATORS", "OMEGA_STAR_FALLBACK",
           "DEFAULT_SPECTRUM_BLOCKS", "DEFAULT_LOCKIN_BLOCKS", "DEFAULT_MEAN_BLOCKS",
           "CONFIG_OPTIONS"]
# Where the chosen estimator is undefined for a run, the first defined one of this order
# stands in, and the analysis says so (omega_star_estimator): near jamming the peak is
# overdamped (paper cell, phi 0.80: Q = 0.93) and the ACF has no significant second lobe,
# so no first maximum; the Gaussian PSD peak sits closest to the ACF's maximum where both
# exist (0-8 % below it in the paper study, the oscillator's omega_0 4-16 %).
OMEGA_STAR_FALLBACK = ("autocorrelation", "gaussian_peak", "damped_oscillator")
# Every within-run error has >= 7 dof (docs/analysis.md, "Errors"): a 2-block error has 1,
# and its own scatter (a factor of several) made the pooling's weights and every p-value
# hinge on noise.
DEFAULT_SPECTRUM_BLOCKS = 8      # jackknife groups of the spectrum's error bars
DEFAULT_LOCKIN_BLOCKS = 8        # blocks of the lock-in's error bars
DEFAULT_MEAN_BLOCKS = 8          # blocks of the record means (P, tau, mu, phi_bulk)
# The keys of a workflow config's `analysis` section -> the `granwaves analyse` options they
# set: the workflow's analyse job passes them so, and `granwaves analyse --config` reads them
# so, so that a run analysed by hand with the study's config gives the workflow's numbers.
CONFIG_OPTIONS = {"omega_star_estimator": "--estimator", "spectrum_blocks": "--blocks",
                  "lockin_blocks": "--lockin-blocks",
                  "segment_periods": "--segment-periods"}
