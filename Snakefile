# granwaves: the paper's figures from DEM sweeps (docs/workflow.md). `snakemake -j2` runs
# config/config.yaml into its results root (results/); `--configfile config/test.yaml` runs
# the tiny CI version *instead*, into its own root (a config given on the command line
# replaces the default one, it is not merged into it). `--config from_datasets=True` draws
# the figures and the comparison from the datasets alone (`make figures`, docs/results.md).
import sys

sys.path.insert(0, f"{workflow.basedir}/src")  # the package of this checkout (as common.smk)
from granwaves.yamlfile import read_yaml  # noqa: E402

if not workflow.overwrite_configfiles:
    # a YAML error named with its file and line (Snakemake's own message names neither)
    read_yaml("config/config.yaml", "workflow configuration")

    configfile: "config/config.yaml"



report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"


# The rules that make runs and datasets; left out when the datasets are the sources.
if not FROM_DATASETS:

    include: "workflow/rules/simulate.smk"
    include: "workflow/rules/reduce.smk"
    include: "workflow/rules/continuum.smk"
    include: "workflow/rules/dispersion.smk"
    include: "workflow/rules/progress.smk"


include: "workflow/rules/figures.smk"


rule all:
    input:
        FIGURES,
        [COMPARISON] if FROM_DATASETS else DATASETS + TABLES,
    default_target: True


# What a reader sees: the figures and the comparison with the paper.
rule figures:
    input:
        FIGURES,
        COMPARISON,
