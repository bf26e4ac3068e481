# granwaves: the paper's figures from DEM sweeps (docs/workflow.md). `snakemake -j2` runs
# config/config.yaml; `--configfile config/test.yaml` runs the tiny CI version *instead*
# (a config given on the command line replaces the default one, it is not merged into it).
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"



report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/dispersion.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/progress.smk"


rule all:
    input:
        FIGURES,
        DATASETS,
        TABLES,
    default_target: True
