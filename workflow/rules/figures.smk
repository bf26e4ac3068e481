# Figures read datasets only. Each figure module is an input, so editing it re-runs that
# figure and nothing else (Snakemake's code trigger sees only the rule body).

FIGURE_INPUTS = {
    1: ["results/datasets/signals.nc", "results/datasets/spontaneous.nc"],
    2: [
        "results/datasets/spontaneous.nc",
        "results/datasets/rheology.nc",
        "results/datasets/continuum.nc",
        "results/datasets/signals.nc",
    ],
    3: ["results/datasets/forced.nc", "results/datasets/continuum.nc"],
}


rule figure:
    input:
        module=lambda w: FIGURE_MODULES[int(w.n)],
        datasets=lambda w: FIGURE_INPUTS[int(w.n)],
    output:
        pdf=report("results/figures/fig{n}.pdf", caption="../report/figure.rst",
                   category="Figures"),
        png=report("results/figures/fig{n}.png", caption="../report/figure.rst",
                   category="Figures"),
    params:
        dpi=config["figures"].get("dpi", 150),
        fig3_phi=config["figures"]["fig3_phi"],
    wildcard_constraints:
        n="[123]",
    log:
        "logs/figures/fig{n}.log",
    resources:
        mem_mb=1500,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-figure {wildcards.n} --datasets {input.datasets}"
        " --dpi {params.dpi} --fig3-phi {params.fig3_phi}"
        " --pdf {output.pdf} --png {output.png} 2> {log}"
