# Runs -> datasets (docs/workflow.md): each reduce reads run files and their analyses and
# writes one CF-style netCDF under results/datasets/. Figures read only these.


rule reduce_spontaneous:
    input:
        runs=study_files("spontaneous", "run.nc"),
        analyses=study_files("spontaneous", "analysis.nc"),
    output:
        "results/datasets/spontaneous.nc",
    params:
        manifest=manifest("spontaneous"),
    log:
        "logs/reduce/spontaneous.log",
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
        runs=study_files("forced", "run.nc"),
        analyses=study_files("forced", "analysis.nc"),
    output:
        "results/datasets/forced.nc",
    params:
        manifest=manifest("forced"),
    log:
        "logs/reduce/forced.log",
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
        "results/datasets/spontaneous.nc",
    output:
        "results/datasets/rheology.nc",
    params:
        group=config["rheology"]["group"],
    log:
        "logs/reduce/rheology.log",
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce rheology --spontaneous {input} --group {params.group}"
        " -o {output} 2> {log}"


rule reduce_signals:
    input:
        reference=run_file("spontaneous", REFERENCE_PATH),
        spontaneous="results/datasets/spontaneous.nc",
    output:
        "results/datasets/signals.nc",
    params:
        reference=REFERENCE_PATH,
        group=config["figures"]["fig1_group"],
    log:
        "logs/reduce/signals.log",
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce signals --reference {input.reference}"
        " --reference-path {params.reference} --spontaneous {input.spontaneous}"
        " --group {params.group} -o {output} 2> {log}"


rule tables:
    input:
        rheology="results/datasets/rheology.nc",
        analyses=study_files("spontaneous", "analysis.nc") + study_files("forced", "analysis.nc"),
    output:
        fit=report("results/tables/rheology_fit.csv", caption="../report/rheology_fit.rst",
                   category="Tables"),
        runs=report("results/tables/runs.csv", caption="../report/runs.rst",
                    category="Tables"),
    params:
        # the run paths are relative to results/runs, beside results/datasets
        root=lambda w, input: str(Path(input.rheology).parents[1] / "runs"),
    log:
        "logs/reduce/tables.log",
    localrule: True
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-tables --rheology {input.rheology} --analyses {input.analyses}"
        " --runs-root {params.root} --fit-csv {output.fit} --runs-csv {output.runs} 2> {log}"


rule compare:
    input:
        spontaneous="results/datasets/spontaneous.nc",
        rheology="results/datasets/rheology.nc",
        forced="results/datasets/forced.nc",
        continuum="results/datasets/continuum.nc",
    output:
        report("results/tables/comparison.md", caption="../report/comparison.rst",
               category="Tables"),
    params:
        rheology_group=config["rheology"]["group"],
        variants_group=config["figures"]["fig1_group"],
        reference=REFERENCE_PATH,
        budget=cli_options(config.get("error_budget", {}), {
            "omega0": "--omega0-budget",
            "forced_amplitude": "--amplitude-budget",
        }),
    log:
        "logs/reduce/compare.log",
    localrule: True
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-compare --spontaneous {input.spontaneous}"
        " --rheology {input.rheology} --forced {input.forced} --continuum {input.continuum}"
        " --rheology-group {params.rheology_group} --variants-group {params.variants_group}"
        " --reference-run {params.reference} {params.budget} -o {output} 2> {log}"
