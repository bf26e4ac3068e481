"""The study's datasets (results/datasets/*.nc, docs/workflow.md): reductions of the runs'
analyses, the rheology fits, the model at the fitted rheology and the comparison with the
paper. Pure functions of Datasets and files; no Snakemake.

    cf.py            CF attributes, provenance, the coordinates that name runs
    runs.py          spontaneous.nc and forced.nc from analysis files and the manifest
    rheology_fit.py  rheology.nc: f(phi), mu(phi), the omega* power law
    model.py         continuum.nc: the model at the fitted rheology, the fitted g
    signals.py       signals.nc: what Fig. 1 and the Fig. 2 insets draw
    compare.py       comparison.md: the study beside the paper's claims, the error budget
    matched.py       each compared quantity's runs at their own phi_bulk, the local slopes
    compare_matched.py  comparison.md's sections at matched phi, kappa_n, the claims
    power_law.py     the omega_0 power law on individual runs, local exponents
    defaults.py      the configurable defaults (no imports)
"""
