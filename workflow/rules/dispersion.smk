# The dispersion relation over modes sin(n pi z/H) (docs/workflow.md): every spontaneous
# run's per-mode spectra, pooled over replicas, beside the continuum model's prediction per
# mode at each run's own phi and shear rate, for the g values of the model curves and the
# g fitted per phi (continuum.nc), uniform and on each run's measured base state (run.nc).
# continuum.nc needs only rheology, spontaneous and forced: no cycle.


rule reduce_dispersion:
    input:
        code=CODE_STAMPS["reduction"],
        analyses=study_files("spontaneous", "analysis.nc"),
        runs=study_files("spontaneous", "run.nc"),
        rheology=f"{ROOT}/datasets/rheology.nc",
        continuum=f"{ROOT}/datasets/continuum.nc",
    output:
        f"{ROOT}/datasets/dispersion.nc",
    params:
        manifest=manifest("spontaneous"),
        group=config["rheology"]["group"],
        options=cli_options(config["continuum"], {"g_values": "--g-values"}),
    log:
        f"{ROOT}/logs/reduce/dispersion.log",
    threads: 2  # the base-state solves, the study's last job (workflow.cores caps it)
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce dispersion --analyses {input.analyses}"
        " --runs {input.runs} --manifest {params.manifest} --rheology {input.rheology}"
        " --fitted-g {input.continuum}:g_fitted --group {params.group}"
        " {params.options} --workers {threads} -o {output} 2> {log}"
