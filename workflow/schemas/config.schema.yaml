# Schema of the workflow config (config/config.yaml), validated at load time by
# snakemake.utils.validate. The run parameters (run_defaults, study bases) refer to
# run.schema.json, which is generated from granwaves.config.RunConfig (`granwaves schema`;
# the test `test_generated_run_schema_is_current` fails if the two differ). Sweep axes are
# checked per resolved run with RunConfig.from_dict when the DAG is built.
# A `default` below is the value a key left out gets: the package's own (the rules pass only
# the keys that are set; `test_schema_defaults_are_the_packages` keeps them in step).
$schema: "https://json-schema.org/draft/2020-12/schema"
description: granwaves workflow configuration
type: object
additionalProperties: false
required: [studies, rheology, continuum, figures]
$defs:
  forcing_axes:
    omega_ratio:
      description: tone angular frequencies in units of the reference omega* (list = tones of one run)
      oneOf:
        - {type: number, exclusiveMinimum: 0}
        - {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
    forcing_amplitude:
      description: force density amplitude of each tone [P/d of the reference run]
      type: number
      exclusiveMinimum: 0
      maximum: 1
    forcing_direction:
      enum: [x, z]
  sweep:
    description: the product of `axes` with the rows of `zip`; at least one of them holds an
      axis (the planner says so, granwaves.pipeline.sweep)
    type: object
    additionalProperties: false
    properties:
      name:
        type: string
        pattern: "^[A-Za-z][A-Za-z0-9_]*$"
      axes:
        description: axis -> list of values; any RunConfig field or forcing axis
        type: object
        additionalProperties:
          type: array
          minItems: 1
      zip:
        description: axis -> list of values, every list of one length; row i takes the i-th
          value of each (as Python's zip), and the rows are taken in product with `axes`
        type: object
        additionalProperties:
          type: array
          minItems: 1
  study:
    type: object
    additionalProperties: false
    properties:
      base:
        description: run parameters of every run of the study
        type: object
      sweeps:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/sweep"}
      start_from_reference:
        description: forced study only; each forced run starts from the final state of its
          spontaneous reference (grains, walls, cell length; RunConfig start_from) instead
          of a new packing, so that its transient only lets the forcing settle
        type: boolean
        default: false
    required: [sweeps]
properties:
  results_root:
    description: the folder that holds every file of this study (runs, datasets, tables,
      figures, logs); each config has its own, so that two studies never touch each
      other's files (a relative path is relative to the repository)
    type: string
    pattern: "^(?!.*(^|/)\\.\\.(/|$))[A-Za-z0-9_./-]*[A-Za-z0-9_-]$"
    default: results
  from_datasets:
    description: draw the figures and the comparison from the datasets under results_root
      alone, taken as sources (no run, analysis or reduction job; `make figures`)
    type: boolean
    default: false
  run_defaults:
    $ref: run.schema.json
  path_keys:
    description: keys named in every run path even where they equal the base
    type: array
    items: {type: string}
  studies:
    type: object
    additionalProperties: false
    required: [spontaneous, forced]   # every dataset and figure needs both
    properties:
      spontaneous:
        allOf:
          - $ref: "#/$defs/study"
          - properties:
              base: {$ref: run.schema.json}
      forced:
        allOf:
          - $ref: "#/$defs/study"
          - properties:
              base:
                type: object
                properties:
                  omega_ratio: {$ref: "#/$defs/forcing_axes/omega_ratio"}
                  forcing_amplitude: {$ref: "#/$defs/forcing_axes/forcing_amplitude"}
                  forcing_direction: {$ref: "#/$defs/forcing_axes/forcing_direction"}
  analysis:
    type: object
    additionalProperties: false
    properties:
      omega_star_estimator:
        description: the omega* that datasets, fits, figures and forced windows use
        enum: [gaussian_peak, autocorrelation, damped_oscillator]
        default: damped_oscillator
      spectrum_blocks:
        description: jackknife groups of a spontaneous record for the error bars (n - 1 dof)
        type: integer
        minimum: 2
        default: 8
      lockin_blocks:
        description: consecutive blocks of a forced record for the lock-in's error bars
        type: integer
        minimum: 2
        default: 8
      segment_periods:
        description: Welch segment length(s) in periods of omega*, tried in order until the
          peak fits succeed (default that of the analysis)
        oneOf:
          - {type: number, exclusiveMinimum: 0}
          - {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
  rheology:
    type: object
    additionalProperties: false
    required: [group]
    properties:
      group: {type: string, description: sweep group of spontaneous runs fitted}
      bulk_group:
        type: string
        description: sweep group of the Lees-Edwards phi scan (Fig. 5, the bulk exponent; other
          Lees-Edwards groups are reduced into bulk.nc too)
        default: bulk
  continuum:
    type: object
    additionalProperties: false
    required: [g_values]
    properties:
      g_values:
        description: bulk viscosities g of the model lines (first solid, second dotted)
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
      omega_ratio_min: {type: number, exclusiveMinimum: 0, default: 0.2}
      omega_ratio_max: {type: number, exclusiveMinimum: 0, default: 2.6}
      n_omega: {type: integer, minimum: 10, maximum: 5000, default: 200}
  error_budget:
    description: the study's targets, checked in results/tables/comparison.md
    type: object
    additionalProperties: false
    properties:
      omega0:
        description: largest relative standard error of the pooled omega_0 per spontaneous
          condition (its replicas pooled)
        type: number
        exclusiveMinimum: 0
        default: 0.05
      forced_amplitude:
        description: largest relative standard error of |chi_z| per forced series
        type: number
        exclusiveMinimum: 0
        default: 0.10
  figures:
    type: object
    additionalProperties: false
    required: [reference, fig1_group, fig3_phi]
    properties:
      reference:
        description: values (over the spontaneous base) of the run drawn in Fig. 1a,b
        type: object
      fig1_group: {type: string}
      fig3_phi: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.9}
      dpi: {type: integer, minimum: 30, maximum: 1200, default: 150}
