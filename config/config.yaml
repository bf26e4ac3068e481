# The paper's study (Trulsson, Bouzid, Claudin, Andreotti), run by `snakemake -j2`.
# Schema: workflow/schemas/config.schema.yaml (+ run.schema.json, generated from RunConfig).
# Every key under run_defaults, base and axes is a RunConfig field (`granwaves schema`),
# except the forcing axes of the forced study (omega_ratio, forcing_amplitude,
# forcing_direction). Any RunConfig field can be a sweep axis; a run's path names the values
# that differ from its study's base: results/runs/<study>/<key~value>/.../run.nc.
#
# ------------------------------------------------------------------ error budget (sizing)
# Targets (error_budget below, checked in results/tables/comparison.md): omega_0 of every
# spontaneous condition, its replicas pooled, with a relative standard error <= 5 %; forced
# |chi_z| <= 10 % per point.
# Frequencies are omega_0 (and Q, FWHM = omega_0/Q) of one damped-oscillator fit of the PSD
# peak of u_hat_z: the estimator the model and the forced runs are compared with; the paper's
# ACF first maximum is kept beside it (docs/analysis.md, "Replicas and conditions").
# Replicas: every spontaneous condition runs as three independent packings (seed 1, 2, 3),
# and so does the forced reference series (phi 0.78, e = 0.5); the reference condition
# (phi 0.78) runs ten (the errors' calibration on independent replicas), the variants the
# conclusions rest on (e = 0.1, e = 0.9, kappa_n x 5) six, kappa_n x 25 two (each costs
# five reference runs); a condition's error pools the
# replicas' jackknife errors (8 groups each) with their scatter (random effects; the scatter of
# the base state between packings is the larger part: P scatters ~7 % at one L).
# Record per replica, sized from the errors the previous full study measured (pooled omega_0
# relative error scales as 1/sqrt(record) where the replicas agree): 100 strain at phi 0.78
# and its variants (2.1-3.0 % pooled at 150), 150 at 0.76-0.77 (narrower peaks: 12-16-period
# Welch segments keep the window's broadening of the peak at a few %), 300 at 0.74, 75 at 0.79,
# 60 at 0.80 (broad, fast peaks: 1.2 % at 150); the H = 80 runs (half the frequency)
# 140 at 0.78 (1.4 % at 200; the floor's 50 periods are 134 strain) and 480 at 0.74.
# Floor: 8 Welch segments of >= 10 periods (50 % overlap), i.e. >= 45 periods (the errors
# are the delete-one-group jackknife over 8 groups of segments: docs/analysis.md, "Errors").
# Forced: each row of tones its own record (zip), from a model of the two previous studies'
# 174 |chi_z| errors (8 and 16 lock-in blocks): log error = series scale + tone factor -
# log(record)/2 + a level per study (residual 0.23 in log). A row's record brings its largest
# expected error to 6 % (the largest of the reference's three replicas); with 16 lock-in
# blocks (error bars with 15 dof, their own noise ~0.2 in log) the model expects ~0.3 of the
# 87 points above 10 % (`benchmarks/forced_records.py EARLIER_forced.nc forced.nc --target
# 0.06`). Rows get 110-270 strain, the 2F rows 60-80 (twice the signal); every lock-in
# block holds a period of its lowest tone at its reference's own omega* (the run configs
# refuse less: 70 strain at 2F, 0.40 omega* was refused, seed 1's omega* being 3.6 V/H).
# Tones per run: three well separated, incommensurate tones share one record, each at
# 0.025/sqrt(3) P/d: the total power of the paper's single tone (three tones of 0.025 P/d
# raised the bulk phi by 0.002 and P by 10-28 %; tests/test_engine_multitone.py).
# A forced run starts from its reference's final state (start_from_reference): the same
# grains, walls and cell length L, no growth, a 15-strain transient; its bulk phi can still
# differ by ~0.002 (forced.nc records phi_bulk and P per point).
# kappa_n = kn/P within 10^3..10^4 at fixed gamma_dot: kn chosen per phi for kappa_n ~ 2e3.
# Cost (`granwaves workflow-estimate config/config.yaml`, per run and in all, at the
# planner's rates: the 2-core AMD EPYC Zen 5's, ~19 ns per particle-step for two jobs side
# by side at dt_fraction 0.08, skin 0.3 d, the published study's measured rate scaled by
# the engine's A/Bs since): 1.89 CPU-hours, 0.95 h with -j2 (the wall cell's paper study
# 1.09, the bulk cells 0.28, the added replicas and kappa_n x 25 0.30, the bulk's variants
# 0.22); with the engine before its numpy error model (0.85x per particle-step, run files
# bit-identical) 2.22 CPU-hours, of which the 1.96 before the variants took 89 min, the
# first ~25 of them sharing the cores with other sessions' work; on a Zen 2 EPYC every run
# costs ~2.2x (BENCHMARKS.md, "Workflow" and "Engine on another CPU").
# ------------------------------------------------------------------------------------------

run_defaults:                 # every run (RunConfig fields, code units rho = d = 1)
  seed: 1
  n_grains: 2000
  gap_height: 40.0            # H/d, between the wall grains' centre lines
  kn: 1.0e+5                  # [rho d^2 gamma_dot^2]; kappa_n ~ 1.2e3 at phi 0.78
  kt_ratio: 0.5
  restitution: 0.5
  friction: 0.4
  dt_fraction: 0.08           # of the lightest pair's t_c: 4x fewer steps than 0.02, every
                              # bulk observable the same within errors at phi 0.76 and 0.80;
                              # limited by the lightest pair's collisions (docs/engine.md,
                              # "Convergence of the numerical parameters")
  shear_rate: 1.0
  transient_strain: 100.0     # the bulk compacts at fixed L for ~50 strain while the wall
                              # layers form (L is fed back from 50 to 90)
  samples_per_strain: 50.0    # Nyquist 157 rad/strain >> omega* (< 20)
  checkpoint_every_strain: 20.0
  neighbour_skin: 0.3         # [d] at dt_fraction 0.08 the list is rebuilt every ~30 steps
                              # at 0.1 d: 0.3 d is ~6 % faster per particle-step at 2000 and
                              # 8000 grains (BENCHMARKS.md, "Skin at the study's time step")
  n_modes: 4                  # the dispersion relation over modes n = 1..4

path_keys: [phi, seed]        # every run path names its phi and its replica

studies:
  spontaneous:
    base:
      record_strain: 100.0    # per replica at phi 0.78 and its variants (budget above)
    sweeps:
      - name: phi_scan        # Fig. 2 and the rheology fit: phi_c - phi from 0.017 to 0.077
        axes:                 # the reference: ten packings (the errors' calibration on
          phi: [0.78]         # independent replicas, docs/analysis.md "Errors")
          seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
      - name: phi_scan        # narrower peaks: 150 strain keeps 16-period Welch segments
        axes:
          phi: [0.77]
          record_strain: [150.0]
          seed: &replicas [1, 2, 3]   # independent packings of each condition
      - name: phi_scan        # kappa_n ~ 2e3 (P ~ 25 at kn 1e5 gave kappa_n 4e3)
        axes:
          phi: [0.76]
          kn: [5.0e+4]
          record_strain: [150.0]
          seed: *replicas
      - name: phi_scan        # the slowest oscillation (omega* ~ 1.3); the bulk compacts for
        axes:                 # ~200 strain: L is fed back from 125 to 225
          phi: [0.74]
          kn: [3.0e+4]
          transient_strain: [250.0]
          record_strain: [300.0]
          seed: *replicas
      - name: phi_scan        # near jamming: stiffer grains keep kappa_n ~ 2e3; faster,
        axes:                 # broader peaks: shorter records meet the budget
          phi: [0.79]
          kn: [3.0e+5]
          record_strain: [75.0]
          seed: *replicas
      - name: phi_scan
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          record_strain: [60.0]
          seed: *replicas
      - name: variants        # Fig. 1c: (kappa_n, kappa_t, e) at phi ~ 0.78; six packings
        axes:                 # of the variants the conclusions rest on (e, kappa_n x 5)
          phi: [0.78]
          restitution: [0.1, 0.9]
          seed: &six [1, 2, 3, 4, 5, 6]
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
          seed: *six
      - name: variants        # kappa_n x 25: the convergence of the damping in kappa_n
        axes:                 # (x 1, x 5, x 25); each run costs 5x the reference's
          phi: [0.78]
          kn: [2.5e+6]
          seed: [1, 2]
      - name: variants
        axes:
          phi: [0.78]
          kt_ratio: [1.0]
          seed: *replicas
      - name: wide_gap        # H = 80 d (same L/H): the reference condition and the lowest
        axes:                 # phi; mode 1 is twice as slow, so twice the record
          phi: [0.78]
          n_grains: [8000]
          gap_height: [80.0]
          record_strain: [140.0]
          seed: *replicas
      - name: wide_gap
        axes:
          phi: [0.74]
          kn: [3.0e+4]
          n_grains: [8000]
          gap_height: [80.0]
          transient_strain: [220.0]
          record_strain: [480.0]
          max_overlap: [0.2]  # the walls move twice as fast as at H = 40: seed 1 met a
                              # 0.101 d overlap (smaller grain) at strain 325, at the
                              # same step again on resume; a linear contact integrates such
                              # a collision as any other (t_c does not depend on the impact
                              # speed), the bound only guards against blow-ups
          seed: [1, 2]        # the study's most expensive runs (0.15 CPU-hours each)
      # The bulk without walls: a Lees-Edwards cell (periodic in z, sliding images) of
      # period L_z = 80 d, so that its modes k_n = 2 pi n / L_z (n = 1..4, k d 0.079-0.31)
      # are the H = 40 wall cell's n pi / H; its phi is imposed (no layers), so no L feedback
      # and no layer to form: a 40-strain transient (60 at phi 0.74); records as the
      # wall cell's mode 1 (the same k_1)
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
          transient_strain: [40.0]
          seed: *replicas
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.77]
          transient_strain: [40.0]
          record_strain: [150.0]
          seed: *replicas
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.76]
          kn: [5.0e+4]
          transient_strain: [40.0]
          record_strain: [150.0]
          seed: *replicas
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.74]
          kn: [3.0e+4]
          transient_strain: [60.0]
          record_strain: [300.0]
          seed: *replicas
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.79]
          kn: [3.0e+5]
          transient_strain: [40.0]
          record_strain: [75.0]
          seed: *replicas
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.80]
          kn: [6.0e+5]
          transient_strain: [40.0]
          record_strain: [60.0]
          seed: *replicas
      # The bulk's variants at phi 0.78 (e = 0.1, 0.9; kappa_n x 5): g from the damping of
      # the bulk's modes per variant (a group apart: Fig. 5 and the bulk exponent take the
      # phi scan of the group `bulk` only)
      - name: bulk_variants
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
          restitution: [0.1, 0.9]
          transient_strain: [40.0]
          seed: *replicas
      - name: bulk_variants
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
          kn: [5.0e+5]
          transient_strain: [40.0]
          seed: *replicas
      - name: bulk            # L_z = 160 d: k_1 d = 0.039, the H = 80 wall cell's mode 1
        axes:                 # (twice the grains, half the frequency: twice the record)
          cell: [lees_edwards]
          gap_height: [160.0]
          n_grains: [4000]
          phi: [0.78]
          transient_strain: [40.0]
          record_strain: [200.0]
          seed: [1, 2]

  forced:
    start_from_reference: true  # each forced run carries on its reference's steady flow
                                # (its final grains, walls and L; docs/workflow.md)
    base:
      record_strain: 80.0     # amplitudes <= 10 % (budget above)
      transient_strain: 15.0  # from the reference's final state: the forcing and the
                              # velocity fluctuations settle within a few strains
      forcing_amplitude: 0.0144  # per tone: three tones with the power of one of the
                                 # paper's F_z^ref ~ 0.025 P/d (0.025 / sqrt 3; README)
      forcing_direction: z
    sweeps:                   # each row of tones has its own record (zip: budget above)
      - name: variants        # Fig. 3's reference series (e = 0.5), three replicas
        axes:
          phi: [0.78]
          seed: *replicas
        zip:
          omega_ratio:
            - [0.40, 0.97, 1.61]
            - [0.55, 1.09, 1.83]
            - [0.70, 1.21, 2.07]
            - [0.84, 1.35, 2.35]
          record_strain: [190.0, 250.0, 190.0, 150.0]
      - name: variants        # e and kn at phi ~ 0.78; the other series have three runs of
        axes:                 # tones (9 from 0.55 to 2.35 omega*, 5 in the g fit's window)
          phi: [0.78]
          restitution: [0.1]
        zip:
          omega_ratio: &tones
            - [0.55, 1.09, 1.83]
            - [0.70, 1.21, 2.07]
            - [0.84, 1.35, 2.35]
          record_strain: [200.0, 160.0, 130.0]
      - name: variants
        axes:
          phi: [0.78]
          restitution: [0.9]
        zip:
          omega_ratio: *tones
          record_strain: [180.0, 140.0, 110.0]
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
        zip:
          omega_ratio: *tones
          record_strain: [210.0, 160.0, 130.0]
      - name: variants        # linearity: chi must not depend on F over the amplitudes used
        axes:                 # (F and 2F: a quadratic correction shows 4x more at 2F than
          phi: [0.78]         # at F/2, and F/2 would need 4x the record for its budget)
          forcing_amplitude: [0.0288]
        zip:
          omega_ratio:
            - [0.40, 0.97, 1.61]
            - [0.55, 1.09, 1.83]
          record_strain: [80.0, 60.0]
      - name: bulk            # the bulk's forced response at k_1 (no walls: the periodic
        axes:                 # model is exact; g without rescaling), from the bulk runs
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
        zip:
          omega_ratio: *tones
          record_strain: [200.0, 160.0, 130.0]
      - name: bulk
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.76]
          kn: [5.0e+4]
        zip:
          omega_ratio: *tones
          record_strain: [270.0, 210.0, 170.0]
      - name: bulk_variants   # the bulk's forced response per variant at phi 0.78
        axes:                 # (from the seed-1 runs of the spontaneous bulk_variants)
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
          restitution: [0.1, 0.9]
        zip:
          omega_ratio: *tones
          record_strain: [200.0, 160.0, 130.0]
      - name: bulk_variants
        axes:
          cell: [lees_edwards]
          gap_height: [80.0]
          phi: [0.78]
          kn: [5.0e+5]
        zip:
          omega_ratio: *tones
          record_strain: [210.0, 160.0, 130.0]
      - name: g_fit           # g "for different volume fractions" (kn of the phi_scan)
        axes:
          phi: [0.76]
          kn: [5.0e+4]
        zip:
          omega_ratio: *tones
          record_strain: [270.0, 210.0, 170.0]
      - name: g_fit
        axes:
          phi: [0.80]
          kn: [6.0e+5]
        zip:
          omega_ratio: *tones
          record_strain: [230.0, 180.0, 140.0]

analysis:
  omega_star_estimator: damped_oscillator  # omega_0 of the peak fit: the study's frequency
                                           # (the paper's ACF maximum is kept beside it)
  spectrum_blocks: 8          # jackknife groups per replica: errors with 7 dof (2 blocks gave
                              # 1 dof, and one replica most of a condition's weight)
  lockin_blocks: 16           # per forced run: an error bar with 15 dof is steadier than with
                              # 7 (its own noise ~18 % against ~26 %), so the budget's margin
                              # for that noise costs less record (budget above)
  # Welch segment lengths [periods of omega*] tried in order until the peak fits converge;
  # lengths of which the record does not hold 8 are skipped.
  segment_periods: [28, 24, 20, 16, 12, 10, 8]

rheology:
  group: phi_scan             # spontaneous runs of the fits (and of Fig. 2)
  bulk_group: bulk            # the Lees-Edwards phi scan (Fig. 5 and the bulk exponent)

error_budget:                 # the targets above, checked in results/tables/comparison.md
  omega0: 0.05                # relative standard error of the pooled omega_0 per condition
  forced_amplitude: 0.10      # relative standard error of |chi_z| per forced point

continuum:
  g_values: [2.0, 0.0]        # model lines of Fig. 3 (solid, dotted)
  omega_ratio_min: 0.2        # frequency axis of the model curves [pi c / H]
  omega_ratio_max: 2.6
  n_omega: 200

figures:
  reference: {phi: 0.78}      # the spontaneous run of Fig. 1a,b (values over the base)
  fig1_group: variants        # Fig. 1c: the reference run plus these
  fig3_phi: 0.78              # Fig. 3 draws the forced runs at this phi
  dpi: 150
