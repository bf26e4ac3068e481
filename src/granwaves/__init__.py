"""granwaves: wave propagation in dense granular shear flows (DEM, analysis, continuum)."""

from importlib.metadata import PackageNotFoundError, version

# The one source of the version is pyproject.toml; the installed metadata carries it here
# (an editable install reads it at install time: `make install` reinstalls when it changes).
try:
    __version__ = version("granwaves")
except PackageNotFoundError:  # the source tree imported without being installed
    __version__ = "0+unknown"
