"""On a real DEM run of the paper's cell (phi ~ 0.78) the spectrum of u_hat_z
has a peak, not a broadband plateau: peak height >= 3x the median spectral level over
0 < omega <= 3 omega*. Slow: one DEM run (growth, 50 strain units of transient, 250
recorded), ~11 min on a shared core.

Set GRANWAVES_DEM_RUN=path/to/run.nc to analyse an existing run file of this cell instead
of simulating one (it must be a spontaneous run at bulk phi within 0.01 of 0.78).
"""

import os

import numpy as np
import pytest
import xarray as xr
from engine_states import EARLIER_NUMERICS

from granwaves.analysis.spectra import welch_psd
from granwaves.analysis.summary import spontaneous_spectrum
from granwaves.config import RunConfig
from granwaves.engine.run import simulate

PEAK_OVER_MEDIAN_MIN = 3.0   # required: a peak, not a plateau
BAND_IN_OMEGA_STAR = 3.0     # the band 0 < omega <= 3 omega*
PHI_ATOL = 0.01
# The paper's cell: ~2000 disks, H = 40 d, phi ~ 0.78, I ~ 0.1; kn = 1e5 gives
# kappa_n = kn / P ~ 2e3, inside the paper's 1e3 - 1e4.
CONFIG = {**EARLIER_NUMERICS, "n_grains": 2000, "gap_height": 40.0, "phi": 0.78,
          "restitution": 0.5, "kn": 1.0e5,
          "transient_strain": 50.0, "record_strain": 250.0, "seed": 1,
          "checkpoint_every_strain": 0.0}


@pytest.fixture(scope="module")
def dem_run():
    path = os.environ.get("GRANWAVES_DEM_RUN")
    if path:
        with xr.open_dataset(path) as ds:
            return ds.load()
    return simulate(RunConfig.from_dict(CONFIG), progress=None)


def peak_over_median(spec: xr.Dataset, omega_star: float) -> float:
    band = (spec.omega > 0) & (spec.omega <= BAND_IN_OMEGA_STAR * omega_star)
    psd = spec.psd.values[band.values]
    return float(psd.max() / np.median(psd))


@pytest.mark.slow
def test_dem_spectrum_has_a_peak(dem_run):
    assert dem_run["forcing_angular_frequency"].size == 0, "needs a spontaneous run"
    assert abs(dem_run.attrs["phi_bulk"] - 0.78) < PHI_ATOL
    spec = spontaneous_spectrum(dem_run)
    a = spec.attrs
    # omega* for the band: the paper's estimator where it is significant, else the Gaussian's
    omega_star = a["omega_star_autocorrelation"]
    if not np.isfinite(omega_star):
        omega_star = a["omega_peak_gaussian"]
    ratio = peak_over_median(spec, omega_star)
    rate = a["shear_rate_bulk"]
    lines = [f"phi_bulk {dem_run.attrs['phi_bulk']:.4f}, kappa_n {dem_run.attrs['kappa_n']:.4g},"
             f" I {dem_run.attrs['inertial_number']:.3g}, bulk shear rate {rate:.4g}"]
    for key in ("omega_star_autocorrelation", "omega_peak_gaussian", "fwhm_gaussian",
                "omega0_oscillator", "quality_oscillator", "fwhm_oscillator"):
        lines.append(f"{key}: {a[key]:.4g} +- {a[key + '_stderr']:.2g} "
                     f"({a[key + '_n_blocks']} blocks)")
    lines.append(f"autocorrelation: {a['omega_star_autocorrelation_status']}")
    lines.append(f"peak / median over 0-{BAND_IN_OMEGA_STAR:g} omega*: {ratio:.3g}")
    print("\n".join(lines))
    assert ratio >= PEAK_OVER_MEDIAN_MIN

    # The criterion can fail: the same samples shuffled in time (white noise of the same
    # variance) have no peak.
    shuffled = np.random.default_rng(0).permutation(dem_run["u_hat_z"].sel(mode=1).values)
    omega, psd = welch_psd(shuffled, a["setting_sampling_interval"],
                           int(a["setting_welch_nperseg"]))
    white = xr.Dataset({"psd": ("omega", psd)}, coords={"omega": omega})
    assert peak_over_median(white, omega_star) < PEAK_OVER_MEDIAN_MIN
