"""granwaves: wave propagation in dense granular shear flows (DEM, analysis, continuum)."""

__version__ = "0.1.0"
