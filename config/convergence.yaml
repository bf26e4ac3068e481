# Convergence of the numerical parameters (time step, normal stiffness) at the two ends of the
# paper's phi range. Run it apart from the study (its own clone or results folder):
#   snakemake -j2 --profile profiles/local --configfile config/convergence.yaml \
#       --until reduce_spontaneous reduce_forced
#   python benchmarks/convergence.py results    # docs/engine.md, "Convergence of the
#                                                # numerical parameters", criterion included
# Observables per setting: P / (rho d^2 gamma_dot_bulk^2), mu, phi_bulk, wall slip, omega_0
# and Q of mode 1 (damped-oscillator fit of the u_hat_z spectrum) and the lock-in chi_z of a
# single tone at the reference run's omega_0.
run_defaults:
  seed: 1
  n_grains: 2000
  gap_height: 40.0
  kt_ratio: 0.5
  restitution: 0.5
  friction: 0.4
  shear_rate: 1.0
  transient_strain: 100.0
  samples_per_strain: 50.0
  checkpoint_every_strain: 20.0
  neighbour_skin: 0.1         # the skin this study ran at (the schema default is now 0.3 d)

analysis:
  omega_star_estimator: damped_oscillator
  spectrum_blocks: 4
  segment_periods: [28, 24, 32, 20, 36, 16, 40]

studies:
  spontaneous:
    base:
      record_strain: 300.0
    sweeps:
      - name: time_step       # kappa_n ~ 2e3 at both ends (kn of the paper study)
        axes:
          phi: [0.76]
          kn: [5.0e+4]
          dt_fraction: [0.02, 0.04, 0.06, 0.08, 0.12, 0.16]
      - name: time_step
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          dt_fraction: [0.02, 0.04, 0.06, 0.08, 0.12, 0.16]
      - name: replicas        # the scatter between runs (independent packings) at fixed
        axes:                 # settings, for the criterion's errors
          phi: [0.76]
          kn: [5.0e+4]
          dt_fraction: [0.02, 0.08]
          seed: [2, 3]
      - name: replicas
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          dt_fraction: [0.08]
          seed: [2, 3]
      - name: stiffness       # kappa_n ~ 1e3 and ~ 1e4 beside the 2e3 above
        axes:
          phi: [0.76]
          kn: [2.5e+4, 2.5e+5]
          dt_fraction: [0.04]
      - name: stiffness
        axes:
          phi: [0.80]
          kn: [3.0e+5]
          dt_fraction: [0.04]
  forced:
    base:
      record_strain: 120.0
      transient_strain: 60.0
      forcing_amplitude: 0.0144
      forcing_direction: z
    sweeps:
      - name: time_step
        axes:
          phi: [0.76]
          kn: [5.0e+4]
          dt_fraction: [0.02, 0.04, 0.06, 0.08, 0.12, 0.16]
          omega_ratio: [[1.0]]
      - name: time_step
        axes:
          phi: [0.80]
          kn: [6.0e+5]
          dt_fraction: [0.02, 0.04, 0.06, 0.08, 0.12, 0.16]
          omega_ratio: [[1.0]]
      - name: stiffness
        axes:
          phi: [0.76]
          kn: [2.5e+4, 2.5e+5]
          dt_fraction: [0.04]
          omega_ratio: [[1.0]]
      - name: stiffness
        axes:
          phi: [0.80]
          kn: [3.0e+5]
          dt_fraction: [0.04]
          omega_ratio: [[1.0]]

rheology:
  group: time_step

continuum:
  g_values: [2.0, 0.0]

figures:
  reference: {phi: 0.76, kn: 5.0e+4, dt_fraction: 0.02}
  fig1_group: stiffness
  fig3_phi: 0.76
