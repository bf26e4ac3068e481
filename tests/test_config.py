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
    ({"restitution": 0.0}, "restitution", "> 0.0"),
    ({"kn": -1.0}, "kn", "> 0.0"),
    ({"phii": 0.7}, "phii", "did you mean 'phi'"),
    ({"dt": 1.0}, "dt", "dt <= 0.1 t_c"),
    ({"gap_height": 6.0}, "gap_height", ">= 5 * diameter_max"),
    ({"n_grains": 3.5}, "n_grains", "int"),
    ({"forcing": [{"direction": "y"}]}, "forcing[0].direction", "'x', 'z'"),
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
