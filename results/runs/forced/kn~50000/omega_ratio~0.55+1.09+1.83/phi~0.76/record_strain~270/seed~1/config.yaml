cell: walls
cell_length: 58.80054378488518
checkpoint_every_strain: 20.0
diameter_distribution: uniform
diameter_max: 1.5
diameter_min: 0.5
dt: null
dt_fraction: 0.08
forcing:
- amplitude: 0.3487057767911656
  angular_frequency: 0.9749641730848115
  direction: z
- amplitude: 0.3487057767911656
  angular_frequency: 1.9322017248408083
  direction: z
- amplitude: 0.3487057767911656
  angular_frequency: 3.2439717031731
  direction: z
friction: 0.4
gap_height: 40.0
growth_strain: 2.0
kn: 50000.0
kt_ratio: 0.5
max_overlap: 0.1
n_grains: 2000
n_modes: 4
neighbour_skin: 0.3
phi: 0.76
phi_tolerance: 0.002
profile_bin_width: 1.0
record_strain: 270.0
restitution: 0.5
samples_per_strain: 50.0
seed: 1
shear_rate: 1.0
start_from: results/runs/spontaneous/kn~50000/phi~0.76/record_strain~150/seed~1/run.nc
threads: 1
transient_strain: 15.0
wall_grain_diameter: 1.0
