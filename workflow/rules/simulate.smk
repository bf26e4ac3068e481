# One run = one job = one file: {ROOT}/runs/<study>/<key~value/...>/run.nc (docs/workflow.md).
# A forced run's config is written only once its spontaneous reference is analysed: P turns
# forcing_amplitude [P/d] into a force per grain, omega* scales omega_ratio.


rule run_config_spontaneous:
    output:
        f"{ROOT}/runs/spontaneous/{{path}}/config.yaml",
    params:
        values=lambda w: quoted_json(RUNS[("spontaneous", w.path)].values),
    log:
        f"{ROOT}/logs/run_config/spontaneous/{{path}}.log",
    localrule: True
    priority: UNBLOCKING
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-config --values {params.values} -o {output} 2> {log}"


rule run_config_forced:
    input:
        # ancient: the tones are placed once; a later re-analysis of the reference (a new
        # analysis version) does not move them, nor rerun the forced run (the run file
        # records the tones it was given; docs/workflow.md, "Forced runs")
        reference=lambda w: ancient(
            run_file("spontaneous", RUNS[("forced", w.path)].reference)
        ),
        reference_analysis=lambda w: ancient(
            run_file("spontaneous", RUNS[("forced", w.path)].reference, "analysis.nc")
        ),
    output:
        f"{ROOT}/runs/forced/{{path}}/config.yaml",
    params:
        values=lambda w: quoted_json(RUNS[("forced", w.path)].values),
        forcing=lambda w: quoted_json(RUNS[("forced", w.path)].forcing),
        lockin_blocks=LOCKIN_BLOCKS,
    log:
        f"{ROOT}/logs/run_config/forced/{{path}}.log",
    localrule: True
    priority: UNBLOCKING
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-config --values {params.values} --forcing {params.forcing}"
        " --reference {input.reference} --reference-analysis {input.reference_analysis}"
        " --lockin-blocks {params.lockin_blocks} -o {output} 2> {log}"


rule simulate:
    input:
        config=f"{ROOT}/runs/{{study}}/{{path}}/config.yaml",
    output:
        run=f"{ROOT}/runs/{{study}}/{{path}}/run.nc",
    params:
        # every attempt appends here; Snakemake deletes {log} before each attempt, so {log}
        # is made a link to this file
        attempts=f"{ROOT}/logs/simulate/{{study}}/{{path}}.log.attempts",
    log:
        f"{ROOT}/logs/simulate/{{study}}/{{path}}.log",
    threads: lambda w: run_of(w).config.threads
    # runs interrupted with a checkpoint resume before new ones start, then the longest
    priority: lambda w: priority_of(w)
    resources:
        mem_mb=lambda w: mem_mb(run_of(w).config),
        runtime=lambda w: runtime_minutes(run_of(w).config),
    conda:
        "../envs/granwaves.yaml"
    shell:
        "touch {params.attempts} && ln -sf \"$(basename {params.attempts})\" {log} && "
        "granwaves simulate {input.config} -o {output.run} >> {params.attempts} 2>&1"


rule analyse:
    input:
        unpack(analyse_inputs),
    output:
        f"{ROOT}/runs/{{study}}/{{path}}/analysis.nc",
    params:
        options=ANALYSIS_OPTIONS,
    log:
        f"{ROOT}/logs/analyse/{{study}}/{{path}}.log",
    priority: UNBLOCKING
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves analyse {input.run} {params.options} -o {output} > {log} 2>&1"


# A stamp per version of the code that makes analysis files and datasets (common.smk,
# CODE_STAMPS): a new hash schedules it, and after it every file made from that code.
rule code_stamp:
    output:
        f"{ROOT}/code/{{kind}}-{{code}}",
    wildcard_constraints:
        kind="analysis|reduction",
        code="[0-9a-f]{16}",
    log:
        f"{ROOT}/logs/code_stamp/{{kind}}-{{code}}.log",
    localrule: True
    conda:
        "../envs/granwaves.yaml"
    shell:
        "touch {output} 2> {log}"
