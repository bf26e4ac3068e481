# The continuum model at the measured rheology (no DEM input but the fitted f, mu and the
# forced runs' phi and omega*): resonance curves for each g, the fitted g, and the
# no-free-parameter frequency of Fig. 2a.


rule continuum:
    input:
        rheology=f"{ROOT}/datasets/rheology.nc",
        spontaneous=f"{ROOT}/datasets/spontaneous.nc",
        forced=f"{ROOT}/datasets/forced.nc",
    output:
        f"{ROOT}/datasets/continuum.nc",
    params:
        options=cli_options(config["continuum"], {
            "g_values": "--g-values",
            "omega_ratio_min": "--omega-ratio-min",
            "omega_ratio_max": "--omega-ratio-max",
            "n_omega": "--n-omega",
        }),
    log:
        f"{ROOT}/logs/continuum/continuum.log",
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce continuum --rheology {input.rheology}"
        " --spontaneous {input.spontaneous} --forced {input.forced}"
        " {params.options} -o {output} 2> {log}"
