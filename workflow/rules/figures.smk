# Figures and the comparison table read datasets only, so this file is all the workflow
# holds when it draws from the datasets alone (from_datasets: true). Each figure module (and
# their shared style, figures/common.py) is an input, so editing it re-runs that figure and
# nothing else (Snakemake's code trigger sees only the rule body).

FIGURE_INPUTS = {
    1: [f"{ROOT}/datasets/signals.nc", f"{ROOT}/datasets/spontaneous.nc"],
    2: [
        f"{ROOT}/datasets/spontaneous.nc",
        f"{ROOT}/datasets/rheology.nc",
        f"{ROOT}/datasets/continuum.nc",
        f"{ROOT}/datasets/signals.nc",
    ],
    3: [f"{ROOT}/datasets/forced.nc", f"{ROOT}/datasets/continuum.nc"],
    4: [f"{ROOT}/datasets/dispersion.nc", f"{ROOT}/datasets/spontaneous.nc"],
    5: [f"{ROOT}/datasets/bulk.nc", f"{ROOT}/datasets/dispersion.nc"],
}

# Plotting options per figure, so that changing one figure's option redraws only that one.
_DPI = cli_options(config["figures"], {"dpi": "--dpi"})
FIGURE_OPTIONS = {
    1: _DPI,
    2: _DPI,
    3: cli_options(config["figures"], {"dpi": "--dpi", "fig3_phi": "--fig3-phi"}),
    4: _DPI,
    5: _DPI,
}


rule figure:
    input:
        module=lambda w: FIGURE_MODULES[int(w.n)],
        style="src/granwaves/figures/common.py",
        datasets=lambda w: FIGURE_INPUTS[int(w.n)],
    output:
        pdf=report(f"{ROOT}/figures/fig{{n}}.pdf", caption="../report/figure.rst",
                   category="Figures"),
        png=report(f"{ROOT}/figures/fig{{n}}.png", caption="../report/figure.rst",
                   category="Figures"),
    params:
        options=lambda w: FIGURE_OPTIONS[int(w.n)],
    wildcard_constraints:
        n="[12345]",
    log:
        f"{ROOT}/logs/figures/fig{{n}}.log",
    resources:
        mem_mb=1500,
        runtime=10,
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-figure {wildcards.n} --datasets {input.datasets}"
        " {params.options}"
        " --pdf {output.pdf} --png {output.png} 2> {log}"


rule compare:
    input:
        spontaneous=f"{ROOT}/datasets/spontaneous.nc",
        rheology=f"{ROOT}/datasets/rheology.nc",
        forced=f"{ROOT}/datasets/forced.nc",
        continuum=f"{ROOT}/datasets/continuum.nc",
        dispersion=f"{ROOT}/datasets/dispersion.nc",
        bulk=[f"{ROOT}/datasets/bulk.nc"] if HAS_BULK else [],
        g=[f"{ROOT}/datasets/g.nc"] if HAS_G else [],
    output:
        report(f"{ROOT}/tables/comparison.md", caption="../report/comparison.rst",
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
        f"{ROOT}/logs/reduce/compare.log",
    localrule: True
    conda:
        "../envs/granwaves.yaml"
    shell:
        "granwaves workflow-compare --spontaneous {input.spontaneous}"
        " --rheology {input.rheology} --forced {input.forced} --continuum {input.continuum}"
        " --dispersion {input.dispersion}"
        + (" --bulk {input.bulk}" if HAS_BULK else "")
        + (" --g {input.g}" if HAS_G else "")
        + " --rheology-group {params.rheology_group} --variants-group {params.variants_group}"
        " --reference-run {params.reference} {params.budget} -o {output} 2> {log}"
