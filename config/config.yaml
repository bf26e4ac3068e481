# The paper's study (Trulsson, Bouzid, Claudin, Andreotti), run by `snakemake -j2`.
# Schema: workflow/schemas/config.schema.yaml (+ run.schema.json, generated from RunConfig).
# Every key under run_defaults, base and axes is a RunConfig field (`granwaves schema`),
# except the forcing axes of the forced study (omega_ratio, forcing_amplitude,
# forcing_direction). Any RunConfig field can be a sweep axis; a run's path names the values
# that differ from its study's base: results/runs/<study>/<key~value>/.../run.nc.
#
# ------------------------------------------------------------------ error budget (sizing)
# Targets (error_budget below, checked in results/tables/comparison.md): omega* with a
# standard error <= 5 % at every phi; forced amplitudes <= 10 %.
# omega* is the paper's: the first maximum of the autocorrelation of u_hat_z; its error is
# the delete-one-block jackknife over 4 blocks: omega* of the record without block k, from
# the pooled autocovariance of the other three, k = 1..4 (docs/model.md, "Block errors and
# jackknife"); the spectral estimators' errors are the spread of the 4 block values
# (Student-t, 3 dof). From a spectral peak of FWHM G, a record of
# T strain units spans N = G T / 2pi independent frequency bins, so a centre is known to
#     s ~ (G/omega*) / sqrt(N) = sqrt(2 pi (G/omega*) / (omega*_code T)),
# omega*_code = omega*/gamma_dot, and the ACF's first maximum does about as well. Measured in
# the paper cell before the jackknife (block standard errors of ACF max / Gaussian PSD peak
# / damped-oscillator fit):
#   phi_bulk 0.752, T = 1200: 1.8 / 2.8 / 2.0 %   (omega*_code 1.33, G/omega* 0.32)
#   phi_bulk 0.762, T = 800:  1.7 / 1.1 / 2.6 %   (kn 5e4; 4.6 / 3.5 / 2.0 % at kn 1e5)
#   phi_bulk 0.779, T = 800:  1.9 / 24 / 2.1 %    (e = 0.9: the block Gaussian fits scatter)
#   phi_bulk 0.781, T = 800:  NaN / 4.8 / 1.0 %   (e = 0.5: one block's ACF lobe is not
#                                                  significant, so no block error: hence
#                                                  the jackknife, whose pooled blocks hold
#                                                  a clear lobe)
# so T = 800 (1200 at 0.74, the slowest oscillation) holds 5 % where the block estimates
# exist; the Gaussian peak, fragile on 200-strain blocks, mainly gives the FWHM, and the
# damped-oscillator fit is the steadiest (its omega_0 sits 5-14 % below the ACF maximum).
# The datasets carry every estimator with its standard error, so the budget is checked,
# not assumed.
# Forced amplitudes: the lock-in error is sqrt(4 pi / (G T)) times the rms spontaneous
# u_hat_z over the response. Measured in the paper cell (phi 0.78, T = 300, three tones of
# 0.025 P/d): 1.2-1.7 % at 0.55-1.8 omega*; at 0.025/sqrt(3) per tone (below) that is
# 2-3 %, and the tails (omega_ratio 0.4, 2.35; responses ~2x weaker) ~6 %: T = 300 holds
# 10 % with little to spare. If forced.nc shows an error e > 10 %, scale record_strain by
# (e/0.1)^2.
# Tones per run: three well separated, incommensurate tones share one record, cutting the
# forced cost by 3. Their summed forcing shifts the mean state (paper cell, phi 0.78, same
# L: three tones of 0.025 P/d raised the bulk phi by 0.002 and P by 10-28 % over one tone), so
# each tone gets 0.025/sqrt(3) P/d: the total power of the paper's single tone, at sqrt(3)
# the relative noise (still within the 10 % budget; the one-tone and three-tone responses
# agree: tests/test_engine_multitone.py).
# A forced run keeps its reference's cell length (cell_length): the same volume, not a
# feedback of its own (P moves ~5 % per 0.001 of bulk phi). Its bulk phi can still differ
# by ~0.002 (the wall layers remember their history; the forcing shifts them): forced.nc
# records phi_bulk and P per point.
# kappa_n = kn/P within 10^3..10^4 at fixed gamma_dot: kn chosen per phi for kappa_n ~ 2e3
# (P/(rho d^2 gd^2) ~ 10 at 0.74 to ~350 at 0.80; dt grows as kn^-1/2, so the softest
# grains the paper allows are the cheapest).
# Cost (`granwaves workflow-estimate config/config.yaml`, per run and in all, at the 22.7 ns
# per particle-step two jobs side by side each get on an idle 2-core machine):
# 1.01 CPU-hours spontaneous (35 runs) + 0.31 CPU-hours forced (31 runs) = 1.33 CPU-hours,
# ~0.66 h with -j2 (replicas of every condition, H = 80 runs);
# 6.1 CPU-hours at the earlier time step of 0.02 t_c (BENCHMARKS.md, "Workflow").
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
  n_modes: 4                  # the dispersion relation over modes n = 1..4

path_keys: [phi, seed]        # every run path names its phi and its replica

studies:
  spontaneous:
    base:
      record_strain: 150.0    # per replica: 3 x 150 strain per condition (budget above)
    sweeps:
      - name: phi_scan        # Fig. 2 and the rheology fit: phi_c - phi from 0.017 to 0.077
        axes:
          phi: [0.77, 0.78]
          seed: &replicas [1, 2, 3]   # independent packings of each condition
      - name: phi_scan        # kappa_n ~ 2e3 (P ~ 25 at kn 1e5 gave kappa_n 4e3)
        axes:
          phi: [0.76]
          kn: [5.0e+4]
          seed: *replicas
      - name: phi_scan        # the slowest oscillation (omega* ~ 1.3); the bulk compacts for
        axes:                 # ~200 strain: L is fed back from 125 to 225
          phi: [0.74]
          kn: [3.0e+4]
          transient_strain: [250.0]
          record_strain: [300.0]
          seed: *replicas
      - name: phi_scan        # near jamming: stiffer grains keep kappa_n ~ 2e3
        axes:
          phi: [0.79]
          kn: [3.0e+5]
          seed: *replicas
      - name: phi_scan
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          seed: *replicas
      - name: variants        # Fig. 1c: (kappa_n, kappa_t, e) at phi ~ 0.78
        axes:
          phi: [0.78]
          restitution: [0.1, 0.9]
          seed: *replicas
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
          seed: *replicas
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
          record_strain: [200.0]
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

  forced:
    base:
      record_strain: 80.0     # amplitudes <= 10 % (budget above)
      transient_strain: 40.0  # the reference's L, fixed: no feedback to wait for
      forcing_amplitude: 0.0144  # per tone: three tones with the power of one of the
                                 # paper's F_z^ref ~ 0.025 P/d (0.025 / sqrt 3; README)
      forcing_direction: z
    sweeps:
      - name: variants        # Fig. 3's reference series (e = 0.5), three replicas
        axes:
          phi: [0.78]
          record_strain: [100.0]
          seed: *replicas
          omega_ratio: &tones_reference
            - [0.40, 0.97, 1.61]
            - [0.55, 1.09, 1.83]
            - [0.70, 1.21, 2.07]
            - [0.84, 1.35, 2.35]
      - name: variants        # e and kn at phi ~ 0.78; the other series have three runs of
        axes:                 # tones (9 from 0.55 to 2.35 omega*, 5 in the g fit's window)
          phi: [0.78]
          restitution: [0.1, 0.9]
          omega_ratio: &tones
            - [0.55, 1.09, 1.83]
            - [0.70, 1.21, 2.07]
            - [0.84, 1.35, 2.35]
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
          omega_ratio: *tones
      - name: variants        # linearity: chi must not depend on F (the tones near resonance)
        axes:
          phi: [0.78]
          forcing_amplitude: [0.0072, 0.0288]
          omega_ratio:
            - [0.40, 0.97, 1.61]
            - [0.55, 1.09, 1.83]
      - name: g_fit           # g "for different volume fractions" (kn of the phi_scan)
        axes:
          phi: [0.76]
          kn: [5.0e+4]
          omega_ratio: *tones
      - name: g_fit
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          omega_ratio: *tones

analysis:
  omega_star_estimator: damped_oscillator  # omega_0 of the peak fit: the study's frequency
                                           # (the paper's ACF maximum is kept beside it)
  spectrum_blocks: 2          # per replica; the replicas give the scatter between runs
  # Welch segment lengths [periods of omega*] tried in order until the peak fits converge;
  # lengths that do not fit 4 per block are skipped.
  segment_periods: [28, 24, 20, 16, 12, 10]

rheology:
  group: phi_scan             # spontaneous runs of the fits (and of Fig. 2)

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
