# Runs -> datasets (SPEC §1): each reduce reads run files and their analyses and writes one
# CF-style netCDF under results/datasets/. Figures read only these.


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
