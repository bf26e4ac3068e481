# The paper's study (Trulsson, Bouzid, Claudin, Andreotti), run by `snakemake -j2`.
# Schema: workflow/schemas/config.schema.yaml (+ run.schema.json, generated from RunConfig).
# Every key under run_defaults, base and axes is a RunConfig field (`granwaves schema`),
# except the forcing axes of the forced study (omega_ratio, forcing_amplitude,
# forcing_direction). Any RunConfig field can be a sweep axis; a run's path names the values
# that differ from its study's base: results/runs/<study>/<key~value>/.../run.nc.
#
# ------------------------------------------------------------------ error budget (sizing)
# Targets: omega* with a standard error <= 5 % at every phi; forced amplitudes <= 10 %.
# omega* from a Gaussian fit of the PSD peak of u_hat_z: with a peak of FWHM G ~ omega*/4
# (paper) and a record of T strain units the peak spans N = G T / 2pi independent
# frequency bins, each with ~100 % scatter, so the centre has a relative error
#     s ~ (G/omega*) / sqrt(N) = 0.25 * sqrt(8 pi / (omega*_code T)),
# omega*_code = omega*/gamma_dot. The smallest omega* (lowest phi = 0.74; pi c/H with
# c = sqrt(f'), f' = 2 b^2/(phi_c-phi)^3 from the 2D values phi_c 0.817, b 0.33 of the earlier
# study, used for sizing only; a test cell at phi 0.785 gave omega*/gd = 6.3 against pi c/H
# = 6.5) is ~1.7, so T = 1200 there gives s ~ 2.8 %, and T = 800 gives 2.7 % at 0.76, 2 % at
# 0.78, < 1.5 % at 0.80: within 5 % with margin for a non-ideal peak. The analysis also
# needs 4 blocks of >= 70 periods (Welch segments of 28 periods), which sets T = 1200 at 0.74. The autocorrelation's first maximum
# is ~4x noisier (shared/notes/statistics.md: +-20 % per 126-strain block, i.e. ~8 % from
# 500 strain units), which is why the budget relies on the spectral-peak estimator; the
# datasets carry the measured block errors, so the budget is checked, not assumed.
# Forced amplitudes: the lock-in noise is sqrt(4 pi / (G T)) times the rms spontaneous
# u_hat_z; with F = 0.025 P/d and Q ~ 4 the resonant response is ~10x that noise at
# T = 300, the tails (omega_ratio 0.4 or 2.3) ~3x weaker: T = 300 is the least record that
# holds ~10 % there. If forced.nc shows an error e > 10 %, scale record_strain by (e/0.1)^2.
# Tones per run: three well separated, incommensurate tones share one record (linear
# regime, checked by the amplitude variants), cutting the forced cost by 3.
# kappa_n = kn/P within 10^3..10^4 at fixed gamma_dot (the paper's protocol): kn = 1e5 for
# phi <= 0.78 (P/(rho d^2 gd^2) ~ 18..80) and kn = 1e6 for phi 0.79, 0.80 (P ~ 150..380).
# Cost (`granwaves workflow-estimate config/config.yaml`, 20 ns per particle-step):
# 3.1 CPU-hours spontaneous (10 runs) + 3.7 CPU-hours forced (32 runs) = 6.8 CPU-hours,
# i.e. ~3.4 h wall with -j2 (plus numba compilation, ~20 s once; the engine measured
# 13.7 ns per particle-step on an idle core, so expect less).
# ------------------------------------------------------------------------------------------

run_defaults:                 # every run (RunConfig fields, code units rho = d = 1)
  seed: 1
  n_grains: 2000
  gap_height: 40.0            # H/d, between the wall grains' centre lines
  kn: 1.0e+5                  # [rho d^2 gamma_dot^2]; kappa_n ~ 1.2e3 at phi 0.78
  kt_ratio: 0.5
  restitution: 0.5
  friction: 0.4
  shear_rate: 1.0
  transient_strain: 50.0      # > 20 (shared/notes/statistics.md: not stationary at 20)
  samples_per_strain: 50.0    # Nyquist 157 rad/strain >> omega* (< 20)
  checkpoint_every_strain: 20.0

studies:
  spontaneous:
    base:
      record_strain: 800.0    # omega* error <= 3 % at every phi (budget above)
    sweeps:
      - name: phi_scan        # Fig. 2 and the rheology fit: phi_c - phi from 0.017 to 0.077
        axes:
          phi: [0.76, 0.77, 0.78]
      - name: phi_scan        # the slowest oscillation: 4 blocks of 70 periods (28-period
        axes:                 # Welch segments) need ~1040 strain units at omega* ~ 1.7
          phi: [0.74]
          record_strain: [1200.0]
      - name: phi_scan        # near jamming: stiffer grains keep kappa_n above 10^3
        axes:
          phi: [0.79, 0.80]
          kn: [1.0e+6]
      - name: variants        # Fig. 1c: (kappa_n, kappa_t, e) at phi ~ 0.78
        axes:
          phi: [0.78]
          restitution: [0.1, 0.9]
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
      - name: variants
        axes:
          phi: [0.78]
          kt_ratio: [1.0]

  forced:
    base:
      record_strain: 300.0    # amplitudes <= 10 % (budget above)
      forcing_amplitude: 0.025   # F_z^ref ~ 0.025 P/d (paper), per tone
      forcing_direction: z
    sweeps:
      - name: variants        # Fig. 3: e, kn and forcing amplitude at phi ~ 0.78
        axes:
          phi: [0.78]
          restitution: [0.1, 0.5, 0.9]
          omega_ratio: &tones
            - [0.40, 0.97, 1.61]
            - [0.55, 1.09, 1.83]
            - [0.70, 1.21, 2.07]
            - [0.84, 1.35, 2.35]
      - name: variants
        axes:
          phi: [0.78]
          kn: [5.0e+5]
          omega_ratio: *tones
      - name: variants
        axes:
          phi: [0.78]
          forcing_amplitude: [0.0125, 0.05]   # linearity: chi must not depend on F
          omega_ratio: *tones
      - name: g_fit           # g "for different volume fractions"
        axes:
          phi: [0.76]
          omega_ratio: *tones
      - name: g_fit
        axes:
          phi: [0.80]
          kn: [1.0e+6]
          omega_ratio: *tones

analysis:
  omega_star_estimator: gaussian_peak   # the PSD-peak centre (the budget relies on it)
  spectrum_blocks: 4          # block errors of omega*, FWHM (Student-t, 3 dof)

rheology:
  group: phi_scan             # spontaneous runs of the fits (and of Fig. 2)

continuum:
  g_values: [2.0, 0.0]        # model lines of Fig. 3 (solid, dotted)
  omega_ratio_min: 0.2        # frequency axis of the model curves [omega*]
  omega_ratio_max: 2.6
  n_omega: 200

figures:
  reference: {phi: 0.78}      # the spontaneous run of Fig. 1a,b (values over the base)
  fig1_group: variants        # Fig. 1c: the reference run plus these
  fig3_phi: 0.78              # Fig. 3 draws the forced runs at this phi
  dpi: 150
