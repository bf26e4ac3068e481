# Runs -> datasets (docs/workflow.md): each reduce reads the runs' analyses (signals and
# dispersion their run files too, or what the published datasets carry for published runs)
# and writes one CF-style netCDF under {ROOT}/datasets/. Figures read only these. The wall
# cell's datasets take the wall cell's runs only, bulk.nc the Lees-Edwards runs.


rule reduce_spontaneous:
    input:
        code=CODE_STAMPS["reduction"],
        runs=RUN_SETS["spontaneous"],
        analyses=study_files("spontaneous", "analysis.nc", WALLS),
    output:
        f"{ROOT}/datasets/spontaneous.nc",
    params:
        manifest=manifest("spontaneous", WALLS),
    log:
        f"{ROOT}/logs/reduce/spontaneous.log",
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce spontaneous --analyses {input.analyses}"
        " --manifest {params.manifest} -o {output} 2> {log}"


rule reduce_forced:
    input:
        code=CODE_STAMPS["reduction"],
        runs=RUN_SETS["forced"],
        analyses=study_files("forced", "analysis.nc", WALLS),
    output:
        f"{ROOT}/datasets/forced.nc",
    params:
        manifest=manifest("forced", WALLS),
    log:
        f"{ROOT}/logs/reduce/forced.log",
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce forced --analyses {input.analyses}"
        " --manifest {params.manifest} -o {output} 2> {log}"


rule reduce_rheology:
    input:
        f"{ROOT}/datasets/spontaneous.nc",
    output:
        f"{ROOT}/datasets/rheology.nc",
    params:
        group=config["rheology"]["group"],
    log:
        f"{ROOT}/logs/reduce/rheology.log",
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce rheology --spontaneous {input} --group {params.group}"
        " -o {output} 2> {log}"


# A published reference (no run file here): its snapshot and trace from the published
# signals.nc (common.smk, CARRIED_DATASETS).
if ("spontaneous", REFERENCE_PATH) not in PUBLISHED:
    SIGNALS_REFERENCE = ["--reference", run_file("spontaneous", REFERENCE_PATH)]
elif "signals" in CARRIED_DATASETS:
    SIGNALS_REFERENCE = ["--carried", CARRIED_DATASETS["signals"]]
else:
    raise WorkflowError(f"{RUN_ROOT}/spontaneous/{REFERENCE_PATH}: the figures' reference is "
                        f"published without its run file and {ROOT}/datasets/signals.nc is "
                        "missing; allowed: a results root holding its published signals.nc")


rule reduce_signals:
    input:
        # (the carried copy is refreshed whenever signals.nc changes: not a reason to rerun)
        reference=(ancient(SIGNALS_REFERENCE[1]) if SIGNALS_REFERENCE[0] == "--carried"
                   else SIGNALS_REFERENCE[1]),
        spontaneous=f"{ROOT}/datasets/spontaneous.nc",
    output:
        f"{ROOT}/datasets/signals.nc",
    params:
        source=shlex.join(SIGNALS_REFERENCE),
        reference=REFERENCE_PATH,
        group=config["figures"]["fig1_group"],
    log:
        f"{ROOT}/logs/reduce/signals.log",
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce signals {params.source}"
        " --reference-path {params.reference} --spontaneous {input.spontaneous}"
        " --group {params.group} -o {output} 2> {log}"


rule tables:
    input:
        rheology=f"{ROOT}/datasets/rheology.nc",
        analyses=study_files("spontaneous", "analysis.nc") + study_files("forced", "analysis.nc"),
    output:
        fit=report(f"{ROOT}/tables/rheology_fit.csv", caption="../report/rheology_fit.rst",
                   category="Tables"),
        runs=report(f"{ROOT}/tables/runs.csv", caption="../report/runs.rst",
                    category="Tables"),
    params:
        # the run paths are relative to {ROOT}/runs, beside {ROOT}/datasets
        root=lambda w, input: str(Path(input.rheology).parents[1] / "runs"),
    log:
        f"{ROOT}/logs/reduce/tables.log",
    localrule: True
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-tables --rheology {input.rheology} --analyses {input.analyses}"
        " --runs-root {params.root} --fit-csv {output.fit} --runs-csv {output.runs} 2> {log}"



# The bulk without walls (docs/continuum.md): the Lees-Edwards runs' modes beside the
# periodic model at each run's phi, at the wall cell's fitted rheology.
if HAS_BULK:

    rule reduce_bulk:
        input:
            code=CODE_STAMPS["reduction"],
            runs=RUN_SETS["bulk"],
            analyses=study_files("spontaneous", "analysis.nc", LEES_EDWARDS),
            rheology=f"{ROOT}/datasets/rheology.nc",
        output:
            f"{ROOT}/datasets/bulk.nc",
        params:
            manifest=manifest("spontaneous", LEES_EDWARDS),
            options=cli_options(config["continuum"], {"g_values": "--g-values"}),
            group=config["rheology"].get("bulk_group", "bulk"),
        log:
            f"{ROOT}/logs/reduce/bulk.log",
        resources:
            mem_mb=2000,
            runtime=10,
        conda:
            "../envs/granwaves.yaml"
        shell:
            "granwaves workflow-reduce bulk --analyses {input.analyses}"
            " --manifest {params.manifest} --rheology {input.rheology}"
            " --group {params.group} {params.options} -o {output} 2> {log}"


# The bulk's forced response: the Lees-Edwards forced runs, as forced.nc (g.nc reads it).
if HAS_BULK_FORCED:

    rule reduce_bulk_forced:
        input:
            code=CODE_STAMPS["reduction"],
            runs=RUN_SETS["bulk_forced"],
            analyses=study_files("forced", "analysis.nc", LEES_EDWARDS),
        output:
            f"{ROOT}/datasets/bulk_forced.nc",
        params:
            manifest=manifest("forced", LEES_EDWARDS),
        log:
            f"{ROOT}/logs/reduce/bulk_forced.log",
        resources:
            mem_mb=2000,
            runtime=10,
        conda:
            "../envs/granwaves.yaml"
        shell:
            "granwaves workflow-reduce bulk_forced --analyses {input.analyses}"
            " --manifest {params.manifest} -o {output} 2> {log}"
