"""The datasets' configurable defaults, in a module without imports, so that the command line
and the workflow read them without loading numpy (config `continuum` and `error_budget`;
workflow/schemas/config.schema.yaml states the same, and a test keeps the two in step)."""

# The model curves of continuum.nc: g values drawn (first solid, second dotted in Fig. 3),
# frequency axis in units of the standing-wave frequency pi c / H, and its number of points.
DEFAULT_G_VALUES = (2.0, 0.0)
DEFAULT_OMEGA_RATIO_RANGE = (0.2, 2.6)
DEFAULT_N_OMEGA = 200
# The study's error budget, checked in comparison.md: the largest relative standard error of
# the pooled omega_0 per spontaneous condition and of |chi_z| per forced point.
DEFAULT_OMEGA0_BUDGET = 0.05
DEFAULT_AMPLITUDE_BUDGET = 0.10
