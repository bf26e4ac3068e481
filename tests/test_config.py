"""RunConfig: defaults valid, errors name key, value and what is allowed."""

import pytest

from granwaves.config import ConfigError, RunConfig, json_schema


def test_defaults_are_valid_and_round_trip():
    cfg = RunConfig()
    cfg.validate()
    assert RunConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.time_step == pytest.approx(cfg.dt_fraction * cfg.contact_duration)


def test_forcing_tones_parsed():
    cfg = RunConfig.from_dict({"forcing": [{"direction": "x", "amplitude": 0.1,
                                            "angular_frequency": 3}]})
    assert cfg.forcing[0].direction == "x" and cfg.forcing[0].angular_frequency == 3.0


@pytest.mark.parametrize("values, key, fragment", [
    ({"phi": 0.95}, "phi", "< 0.9"),
    ({"phi": "high"}, "phi", "a number"),
    ({"restitution": 0.0}, "restitution", ">= 0.001"),
    ({"dt_fraction": 1e-9}, "dt_fraction", ">= 0.0001"),
    ({"dt": 1e-300}, "dt", "0.0001 t_c <= dt"),
    ({"kn": 10**400}, "kn", "beyond the range of a float"),
    ({"cell_length": 1e300}, "cell_length", "<= 1000000.0"),
    ({"kn": -1.0}, "kn", "> 0.0"),
    ({"phii": 0.7}, "phii", "did you mean 'phi'"),
    ({"dt": 1.0}, "dt", "dt <= 0.25 t_c"),
    ({"gap_height": 6.0}, "gap_height", ">= 5 * diameter_max"),
    ({"n_grains": 3.5}, "n_grains", "int"),
    ({"forcing": [{"direction": "y"}]}, "forcing[0].direction", "'x', 'z'"),
    ({"phi": 0.0}, "phi", "> 0.0"),
    ({"phi": True}, "phi", "a number"),
    ({"restitution": 1.2}, "restitution", "<= 1.0"),
    ({"kn": "stiff"}, "kn", "a number"),
    ({"kt_ratio": -0.5}, "kt_ratio", ">= 0.0"),
    ({"friction": -0.1}, "friction", ">= 0.0"),
    ({"dt_fraction": 0.5}, "dt_fraction", "<= 0.25"),
    ({"dt": -1e-5}, "dt", "> 0.0"),
    ({"shear_rate": 0.0}, "shear_rate", "> 0.0"),
    ({"n_grains": 10}, "n_grains", ">= 50"),
    ({"n_grains": 60, "gap_height": 200.0}, "n_grains", "cell length"),
    ({"diameter_min": 1.6}, "diameter_min", "diameter_min <= diameter_max"),
    ({"diameter_distribution": "gaussian"}, "diameter_distribution", "uniform_area"),
    ({"gap_height": 2.0}, "gap_height", ">= 5.0"),
    ({"cell_length": 20.0}, "cell_length", "global area fraction below 0.9"),
    ({"cell_length": 0.0}, "cell_length", "> 0.0"),
    ({"record_strain": 0}, "record_strain", "> 0.0"),
    ({"samples_per_strain": 0.5}, "samples_per_strain", ">= 1.0"),
    ({"seed": -3}, "seed", ">= 0"),
    ({"seed": 1.5}, "seed", "int"),
    ({"phi": float("nan")}, "phi", "finite"),
    ({"forcing": [{"direction": "z", "amplitude": 1.0, "angular_frequency": 0.0}]},
     "forcing[0].angular_frequency", "> 0"),
    ({"forcing": [{"direction": "z", "amplitude": -1.0}]}, "forcing[0].amplitude", ">= 0"),
    ({"forcing": [{"omega": 3.0}]}, "forcing[0]", "allowed: a mapping with keys"),
    ({"forcing": "loud"}, "forcing", "a list of tones"),
    ({"wall_grain_diameter": 0.0}, "wall_grain_diameter", "> 0.0"),
    ({"max_overlap": 0.9}, "max_overlap", "<= 0.5"),
])
def test_bad_values_refused(values, key, fragment):
    with pytest.raises(ConfigError) as err:
        RunConfig.from_dict(values)
    msg = str(err.value)
    assert key in msg and fragment in msg


def test_json_schema_matches_fields():
    schema = json_schema()
    assert set(schema["properties"]) == set(RunConfig().to_dict())
    assert schema["properties"]["phi"]["exclusiveMaximum"] == 0.9


def test_every_problem_reported_at_once():
    with pytest.raises(ConfigError) as err:
        RunConfig.from_dict({"phi": 2.0, "restitution": -1.0})
    assert len(err.value.problems) == 2


def test_numeric_strings_from_yaml_are_numbers():
    """PyYAML reads 1e6 (no dot) as a string; a numeric literal is accepted as a number."""
    assert RunConfig.from_dict({"kn": "1e5"}).kn == 1e5


def test_cli_check_refuses_with_exit_status_2(tmp_path, capsys):
    from granwaves.cli import main

    path = tmp_path / "run.yaml"
    path.write_text("phi: 0.78\nrestitutoin: 0.5\n")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "restitutoin" in err and "did you mean 'restitution'" in err
