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
    4: ["results/datasets/dispersion.nc"],
}

# Plotting options per figure, so that changing one figure's option redraws only that one.
_DPI = cli_options(config["figures"], {"dpi": "--dpi"})
FIGURE_OPTIONS = {
    1: _DPI,
    2: _DPI,
    3: cli_options(config["figures"], {"dpi": "--dpi", "fig3_phi": "--fig3-phi"}),
    4: _DPI,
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
        options=lambda w: FIGURE_OPTIONS[int(w.n)],
    wildcard_constraints:
        n="[1234]",
    log:
        "logs/figures/fig{n}.log",
    resources:
        mem_mb=1500,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-figure {wildcards.n} --datasets {input.datasets}"
        " {params.options}"
        " --pdf {output.pdf} --png {output.png} 2> {log}"
