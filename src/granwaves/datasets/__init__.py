"""The study's datasets (results/datasets/*.nc): reductions of runs, fits, the model at the
fitted rheology and the comparison with the paper. Pure functions of Datasets; no Snakemake."""
