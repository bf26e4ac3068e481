"""Analysis of run records (docs/model.md, "Analysis"): spectra, lock-in, rheology fits, run
summaries.

Pure functions on numpy arrays (time, signal) and on run Datasets as described in
docs/run-file.md; nothing here knows the engine's internals.

    series.py    input checks and block splitting shared by every estimator
    blocks.py    block statistics: Estimate (value, standard error, Student-t interval)
    spectra.py   autocorrelation, Welch PSD, Gaussian and damped-oscillator peak fits
    lockin.py    lock-in amplifier at one or several forcing tones, linearity check
    rheology.py  fits of f(phi), mu(phi) and of the omega* exponent, identifiability
    matched.py   comparisons at a matched phi: local log slopes, corrected ratios, Welch t
    summary.py   the same on run Datasets: steady_state, spontaneous_spectrum, forced_response,
                 forced_linearity
    per_run.py   the one analysis of a run file (granwaves analyse, the workflow's analyse
                 job): segment retries, NaN fallback, the study's omega* estimator
    defaults.py  its defaults and the omega* estimators' names (no imports)
    synthetic.py noise-driven damped oscillator with an exact spectrum (tests, checks)
    commands.py  `granwaves analyse RUN.nc`
"""
