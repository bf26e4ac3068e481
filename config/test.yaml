# Tiny version of config/config.yaml for CI: the whole workflow in a few minutes on 2 cores.
# A narrow cell of the paper's height (400 grains, H = 40 d, length ~11 d): the spontaneous
# mode sin(pi z/H) is damped as 1/H^2, so a short cell (H = 15 d) shows no significant
# oscillation (autocorrelation lobe below its noise), while this one has Q ~ 2. Records are
# short (360 strain units, 2 blocks), but there are enough phi values for every fit
# (7 for f(phi) and mu(phi), 2 forced phi values for g), and two replicas (seeds 1, 2) of
# phi 0.76 and of the reference phi 0.78, spontaneous and forced, so that the pooling of
# replicas runs (about +26 % of the cost). Its numbers test the plumbing, not the physics:
# they miss the error budget of config/config.yaml by design.
# Its own results root: the tiny study never touches the published reference in results/.
results_root: results-tiny

run_defaults:
  seed: 1
  n_grains: 400
  gap_height: 40.0
  kn: 2.0e+5                  # kappa_n ~ 2.6e3 at phi 0.78, ~900 at 0.80 (1e5 overlapped
                              # beyond max_overlap = 0.1 d at phi 0.80)
  restitution: 0.5
  transient_strain: 10.0
  samples_per_strain: 40.0
  checkpoint_every_strain: 0.0
  dt_fraction: 0.02           # the numerics its records and Welch segments were sized at
  neighbour_skin: 0.1         # (config/config.yaml's 0.08 and 0.3 d are the schema defaults)
  n_modes: 4                  # the dispersion relation over modes 1..4 (dispersion.nc, Fig. 4)

path_keys: [phi, seed]        # as config/config.yaml: every path names its replica

analysis:
  omega_star_estimator: damped_oscillator   # the study's
  spectrum_blocks: 2
  # Welch segment lengths tried in order: the Gaussian fit of a ragged peak refuses most
  # lengths (a phi 0.76 run of this cell: 16, 18, 20, 22, 24, 28 failed, 26 fitted).
  segment_periods: [24, 20, 26, 28, 22, 18, 30, 16]

studies:
  spontaneous:
    base:
      record_strain: 360.0      # 2 blocks of 5 x 24 / 2 = 60 periods at omega* ~ 2.2 (phi 0.76)
    sweeps:
      - name: phi_scan          # 5 phi in 0.76..0.80 left delta_mu, a unidentified (rel. err 0.6)
        axes:
          phi: [0.74, 0.75, 0.76, 0.77, 0.78, 0.79, 0.80]
      - name: variants
        axes:
          phi: [0.78]
          restitution: [0.2]
      - name: phi_scan          # a second replica of two conditions
        axes:
          phi: [0.76, 0.78]
          seed: [2]
  forced:
    start_from_reference: true   # as the study: each forced run carries on its reference
    base:
      record_strain: 80.0        # 8 lock-in blocks must each hold a period of the lowest tone
      forcing_amplitude: 0.025
      forcing_direction: z
    sweeps:
      - name: variants
        axes:
          phi: [0.78]
          forcing_amplitude: [0.025, 0.05]
          omega_ratio: [[0.5, 1.13], [0.8, 1.45]]
      - name: variants          # a second replica of the reference series
        axes:
          phi: [0.78]
          seed: [2]
          omega_ratio: [[0.5, 1.13], [0.8, 1.45]]
      - name: g_fit
        axes:
          phi: [0.76]
          omega_ratio: [[0.5, 1.13], [0.8, 1.45]]

rheology:
  group: phi_scan

continuum:
  g_values: [2.0, 0.0]
  omega_ratio_min: 0.2
  omega_ratio_max: 2.6
  n_omega: 60

figures:
  reference: {phi: 0.78}
  fig1_group: variants
  fig3_phi: 0.78
  dpi: 80
