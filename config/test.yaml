# Tiny version of config/config.yaml for CI: the whole workflow in a few minutes on 2 cores.
# Small cell (300 grains, H = 15 d), short records; enough phi values for every fit
# (5 for f(phi) and mu(phi), 2 forced phi values for g). Numbers from it test the plumbing,
# not the physics: they miss the error budget of config/config.yaml by design.
run_defaults:
  seed: 1
  n_grains: 300
  gap_height: 15.0
  kn: 1.0e+5                  # kappa_n ~ 1e3 at phi 0.78
  restitution: 0.5
  transient_strain: 10.0
  samples_per_strain: 40.0
  checkpoint_every_strain: 0.0

studies:
  spontaneous:
    base:
      record_strain: 60.0
    sweeps:
      - name: phi_scan
        axes:
          phi: [0.74, 0.76, 0.77, 0.78, 0.80]
      - name: variants
        axes:
          phi: [0.78]
          restitution: [0.2]
  forced:
    base:
      record_strain: 40.0
      forcing_amplitude: 0.05
      forcing_direction: z
    sweeps:
      - name: variants
        axes:
          phi: [0.78]
          forcing_amplitude: [0.05, 0.1]
          omega_ratio: [[0.5, 1.13, 1.9], [0.8, 1.45]]
      - name: g_fit
        axes:
          phi: [0.76]
          omega_ratio: [[0.5, 1.13, 1.9], [0.8, 1.45]]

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
  fig2_group: phi_scan
  fig3_phi: 0.78
  dpi: 80
