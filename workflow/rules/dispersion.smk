# The dispersion relation over modes sin(n pi z/H) (docs/workflow.md): every spontaneous
# run's per-mode spectra, pooled over replicas, beside the continuum model's prediction per
# mode at each run's own phi and shear rate, for the g values of the model curves and the
# g fitted per phi (continuum.nc), uniform and on each run's measured base state (run.nc;
# for a published run without one, as the published dispersion.nc has it, while the
# rheology fit is unchanged).
# continuum.nc needs only rheology, spontaneous and forced: no cycle.


rule reduce_dispersion:
    input:
        code=CODE_STAMPS["reduction"],
        analyses=study_files("spontaneous", "analysis.nc", WALLS),
        runs=[f for f in run_file_words("spontaneous", WALLS) if f != "-"],
        # published runs' base states (common.smk, CARRIED_DATASETS)
        carried=[ancient(f) for n, f in CARRIED_DATASETS.items() if n == "dispersion"],
        rheology=f"{ROOT}/datasets/rheology.nc",
        continuum=f"{ROOT}/datasets/continuum.nc",
    output:
        f"{ROOT}/datasets/dispersion.nc",
    params:
        manifest=manifest("spontaneous", WALLS),
        group=config["rheology"]["group"],
        options=cli_options(config["continuum"], {"g_values": "--g-values"}),
        runs=shlex.join(run_file_words("spontaneous", WALLS)),
        carried=lambda w, input: shlex.join(["--carried", *input.carried] if input.carried
                                            else []),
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
        " --runs {params.runs} {params.carried} --manifest {params.manifest} --rheology {input.rheology}"
        " --fitted-g {input.continuum}:g_fitted --group {params.group}"
        " {params.options} --workers {threads} -o {output} 2> {log}"
