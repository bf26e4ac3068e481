"""`granwaves resonance`: the file it writes and the inputs it refuses."""

import numpy as np
import pytest
import xarray as xr

from granwaves.cli import main
from granwaves.continuum import forced
from granwaves.continuum.rheology_law import TRULSSON_2012_2D


def test_writes_curves_for_several_g(tmp_path):
    out = tmp_path / "res.nc"
    rc = main(["resonance", "--preset", "trulsson2012", "--phi", "0.78", "--gap", "40",
               "--g", "2", "0", "--n-omega", "12", "--out", str(out)])
    assert rc == 0
    with xr.open_dataset(out) as ds:
        assert ds.amplitude_z.dims == ("g", "omega") and list(ds.g.values) == [2.0, 0.0]
        assert ds.attrs["convergence_relative_change"] < 1e-6
        assert ds.attrs["rheology_mu_c"] == 0.28 and "git_commit" in ds.attrs
        omega0 = forced.standing_wave_frequency(TRULSSON_2012_2D, 0.78, 40.0)
        assert float(ds.omega[0]) == pytest.approx(0.2 * omega0)
        direct = forced.resonance_curves(TRULSSON_2012_2D.replace(g=0.0), 0.78, 40.0,
                                         ds.omega.values)
        assert np.allclose(ds.amplitude_z.sel(g=0.0), direct.amplitude_z, rtol=1e-12)


def test_explicit_parameters_and_range(tmp_path):
    out = tmp_path / "res.nc"
    rc = main(["resonance", "--phi-c", "0.83", "--a", "0.4", "--b", "0.3", "--mu-c", "0.3",
               "--delta-mu", "0.5", "--g", "1", "--phi", "0.8", "--gap", "30",
               "--omega-min", "1", "--omega-max", "10", "--n-omega", "5", "--out", str(out)])
    assert rc == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["rheology_phi_c"] == 0.83 and ds.attrs["gap"] == 30.0
        assert np.allclose(ds.omega, np.geomspace(1, 10, 5))


@pytest.mark.parametrize("args, message", [
    (["--phi", "0.9"], "phi: 0.9"),
    (["--phi", "0.78", "--gap", "-1"], "gap (H): -1.0"),
    (["--omega-min", "-1"], "--omega-min: -1.0"),
    (["--b", "0"], "rheology.b: 0.0"),
    (["--g", "-2"], "rheology.g: -2.0"),
])
def test_bad_input_exits_2_with_message(tmp_path, capsys, args, message):
    base = {"--phi": "0.78", "--gap": "40"}
    argv = ["resonance", "--preset", "trulsson2012", "--out", str(tmp_path / "x.nc")]
    for key, value in base.items():
        if key not in args:
            argv += [key, value]
    assert main(argv + args) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


def test_missing_parameters_are_named(tmp_path, capsys):
    rc = main(["resonance", "--phi", "0.78", "--gap", "40", "--out", str(tmp_path / "x.nc")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "--phi-c: missing" in err and "--delta-mu: missing" in err


def test_resonance_frequency_line(tmp_path):
    out = tmp_path / "line.nc"
    rc = main(["resonance-frequency", "--preset", "trulsson2012", "--gap", "40",
               "--distance", "0.01", "0.06", "--n-phi", "4", "--out", str(out)])
    assert rc == 0
    with xr.open_dataset(out) as ds:
        assert ds.standing_wave_frequency.dims == ("phi",)
        assert np.allclose(ds.phi_c_distance, np.geomspace(0.06, 0.01, 4))
        # omega ~ (phi_c - phi)^(-3/2) at fixed gamma_dot (Fig. 2a's slope)
        slope = np.polyfit(np.log(ds.phi_c_distance), np.log(ds.standing_wave_frequency), 1)[0]
        assert slope == pytest.approx(-1.5, abs=1e-12)
        ratio = ds.zero_phase_frequency / ds.standing_wave_frequency
        assert np.all(np.abs(ratio - 1) < 0.05)
        assert ds.zero_phase_frequency.attrs["units"] == "gamma_dot"


def test_resonance_frequency_refuses_bad_range(tmp_path, capsys):
    rc = main(["resonance-frequency", "--preset", "trulsson2012", "--gap", "40",
               "--distance", "0.06", "0.01", "--out", str(tmp_path / "x.nc")])
    assert rc == 2 and "--distance" in capsys.readouterr().err
