# granwaves: the paper's figures from DEM sweeps (SPEC §1). `snakemake -j2` runs
# config/config.yaml; `--configfile config/test.yaml` the tiny CI version.
configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        FIGURES,
        DATASETS,
    default_target: True
