# The continuum model at the measured rheology (no DEM input but the fitted f, mu and the
# forced runs' phi and omega*): resonance curves for each g, the fitted g, and the
# no-free-parameter frequency of Fig. 2a.


rule continuum:
    input:
        rheology="results/datasets/rheology.nc",
        spontaneous="results/datasets/spontaneous.nc",
        forced="results/datasets/forced.nc",
    output:
        "results/datasets/continuum.nc",
    params:
        g_values=" ".join(str(g) for g in config["continuum"]["g_values"]),
        omega_min=config["continuum"].get("omega_ratio_min", 0.2),
        omega_max=config["continuum"].get("omega_ratio_max", 2.6),
        n_omega=config["continuum"].get("n_omega", 200),
    log:
        "logs/continuum/continuum.log",
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-reduce continuum --rheology {input.rheology}"
        " --spontaneous {input.spontaneous} --forced {input.forced}"
        " --g-values {params.g_values} --omega-ratio-range {params.omega_min}"
        " {params.omega_max} --n-omega {params.n_omega} -o {output} 2> {log}"
