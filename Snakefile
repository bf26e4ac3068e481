# granwaves: the paper's figures from DEM sweeps (docs/workflow.md). `snakemake -j2` runs
# config/config.yaml; `--configfile config/test.yaml` runs the tiny CI version *instead*
# (a config given on the command line replaces the default one, it is not merged into it).
import sys

sys.path.insert(0, f"{workflow.basedir}/src")  # the package of this checkout (as common.smk)
from granwaves.yamlfile import read_yaml  # noqa: E402

if not workflow.overwrite_configfiles:
    # a YAML error named with its file and line (Snakemake's own message names neither)
    read_yaml("config/config.yaml", "workflow configuration")

    configfile: "config/config.yaml"



report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/progress.smk"


rule all:
    input:
        FIGURES,
        DATASETS,
        TABLES,
    default_target: True
