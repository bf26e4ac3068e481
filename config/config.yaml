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
# study, used for sizing only) is ~1.7, so T = 800 gives s ~ 3.4 % (2 % at phi 0.78, < 1.5 %
# at 0.80): within 5 % with margin for a non-ideal peak. The autocorrelation's first maximum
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
# 3.0 CPU-hours spontaneous (10 runs) + 3.7 CPU-hours forced (32 runs) = 6.7 CPU-hours,
# i.e. ~3.3 h wall with -j2 (plus numba compilation, ~20 s once).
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
      record_strain: 800.0    # omega* error <= 3.4 % at the lowest phi (budget above)
    sweeps:
      - name: phi_scan        # Fig. 2 and the rheology fit: phi_c - phi from 0.017 to 0.077
        axes:
          phi: [0.74, 0.76, 0.77, 0.78]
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

rheology:
  group: phi_scan             # spontaneous runs that the f(phi), mu(phi) fits use

continuum:
  g_values: [2.0, 0.0]        # model lines of Fig. 3 (solid, dotted)
  omega_ratio_min: 0.2        # frequency axis of the model curves [omega*]
  omega_ratio_max: 2.6
  n_omega: 200

figures:
  reference: {phi: 0.78}      # the spontaneous run of Fig. 1a,b (values over the base)
  fig1_group: variants        # Fig. 1c: the reference run plus these
  fig2_group: phi_scan
  fig3_phi: 0.78              # Fig. 3 draws the forced runs at this phi
  dpi: 150
