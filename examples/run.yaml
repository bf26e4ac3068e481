# One run of the published study's reference condition by hand (granwaves schema lists every
# key; a key left out takes its default, the study's numerics among them):
#   .venv/bin/granwaves check examples/run.yaml             # resolved, with its expected cost
#   .venv/bin/granwaves simulate examples/run.yaml -o run.nc
#   .venv/bin/granwaves analyse run.nc
# The same values as results/runs/spontaneous/phi~0.78/seed~1/config.yaml, so its analysis
# there is what to compare with (a run of another machine or engine version is a new
# trajectory: it agrees within errors, not bit for bit).
seed: 1
phi: 0.78                   # target bulk area fraction
kn: 1.0e+5                  # kappa_n = kn / P ~ 1.2e3
restitution: 0.5
record_strain: 100.0
n_modes: 4
checkpoint_every_strain: 20.0
