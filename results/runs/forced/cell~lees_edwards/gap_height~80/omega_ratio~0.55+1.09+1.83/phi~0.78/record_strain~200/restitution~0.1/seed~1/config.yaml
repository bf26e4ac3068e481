cell: lees_edwards
cell_length: 27.311311260119602
checkpoint_every_strain: 20.0
diameter_distribution: uniform
diameter_max: 1.5
diameter_min: 0.5
dt: null
dt_fraction: 0.08
forcing:
- amplitude: 1.2246411131987318
  angular_frequency: 2.715983507959665
  direction: z
- amplitude: 1.2246411131987318
  angular_frequency: 5.382585497592791
  direction: z
- amplitude: 1.2246411131987318
  angular_frequency: 9.036817853756704
  direction: z
friction: 0.4
gap_height: 80.0
growth_strain: 2.0
kn: 100000.0
kt_ratio: 0.5
max_overlap: 0.1
n_grains: 2000
n_modes: 4
neighbour_skin: 0.3
phi: 0.78
phi_tolerance: 0.002
profile_bin_width: 1.0
record_strain: 200.0
restitution: 0.1
samples_per_strain: 50.0
seed: 1
shear_rate: 1.0
start_from: results/runs/spontaneous/cell~lees_edwards/gap_height~80/phi~0.78/restitution~0.1/seed~1/transient_strain~40/run.nc
threads: 1
transient_strain: 15.0
wall_grain_diameter: 1.0
