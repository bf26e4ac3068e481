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


# g per forced condition (docs/continuum.md, "g in the wall cell"): the wall cell on the
# base-state model, each run's base state carrying its reference condition's measured base
# state (dispersion.nc), with the systematics of the base-state choices; Lees-Edwards forced
# conditions on the periodic model, and g from the damping of the bulk's spontaneous modes
# (bulk.nc).
rule g:
    input:
        code=CODE_STAMPS["reduction"],
        forced=f"{ROOT}/datasets/forced.nc",
        rheology=f"{ROOT}/datasets/rheology.nc",
        dispersion=f"{ROOT}/datasets/dispersion.nc",
        bulk_forced=[f"{ROOT}/datasets/bulk_forced.nc"] if HAS_BULK_FORCED else [],
        bulk=[f"{ROOT}/datasets/bulk.nc"] if HAS_BULK else [],
    output:
        f"{ROOT}/datasets/g.nc",
    log:
        f"{ROOT}/logs/continuum/g.log",
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce g --forced {input.forced} --rheology {input.rheology}"
        " --dispersion {input.dispersion}"
        + (" --bulk-forced {input.bulk_forced}" if HAS_BULK_FORCED else "")
        + (" --bulk {input.bulk}" if HAS_BULK else "")
        + " -o {output} 2> {log}"
