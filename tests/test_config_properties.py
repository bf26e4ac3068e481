"""Properties of RunConfig.from_dict on generated run configurations.

1. Any mapping of keys to values (RunConfig's fields with valid and invalid types and values,
   unknown and misspelt keys, forcing tones good and bad) is either refused with a
   ConfigError whose message names each offending key, or accepted as a config that
   round-trips; never another exception.
2. Accepted small cells (few grains, a fraction of a strain) prepare and step through the
   engine's public entry point, `simulate`, without error.

Hypothesis runs derandomized under the "ci" profile, so CI sees the same examples every
time; GRANWAVES_HYPOTHESIS_PROFILE=explore draws new ones (more of them).
"""

import dataclasses
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.strategies import composite

from granwaves.config import MAX_DT_FRACTION, TONE_DIRECTIONS, ConfigError, RunConfig

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("explore", deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
PROFILE = settings.get_profile(os.environ.get("GRANWAVES_HYPOTHESIS_PROFILE", "ci"))
SCALE = 5 if os.environ.get("GRANWAVES_HYPOTHESIS_PROFILE") == "explore" else 1

FIELDS = {f.name: f for f in dataclasses.fields(RunConfig)}
# Integers beyond float's range make from_dict raise OverflowError for a float field (a
# defect, pinned by test_huge_integer_for_a_float_field_is_a_config_error below): the
# property draws integers well inside float's range.
INT_LIMIT = 10**15
# Restitution coefficients below ~1e-12 reach no damping ratio the contact law can invert
# (a defect, pinned below): the property draws e >= this.
MIN_RESTITUTION = 1e-6
# Positive numbers so small that a derived quantity underflows to 0 (a grain mass from
# diameter_min = 5e-324, a time step from dt_fraction = 5e-324) are accepted and then fail
# (defects, pinned below): the property draws fields bounded by "> 0" from this up.
MIN_POSITIVE = 1e-100


def _kind(f):
    return f.type if isinstance(f.type, str) else f.type.__name__


# ---------------------------------------------------------------------- value strategies
def _in_range(f, draw):
    """A value of the right type inside f's bounds (a number possibly written as an int or a
    numeric string, as YAML and `--set` deliver them)."""
    m, kind = f.metadata, _kind(f)
    if m["enum"] is not None:
        return draw(st.sampled_from(m["enum"]))
    lo = m["minimum"] if m["minimum"] is not None else m["exclusive_minimum"]
    hi = m["maximum"] if m["maximum"] is not None else m["exclusive_maximum"]
    if kind == "int":
        lo_i = math.ceil(lo) if lo is not None else -INT_LIMIT
        hi_i = math.floor(hi) if hi is not None else INT_LIMIT
        if m["exclusive_minimum"] is not None and lo_i == lo:
            lo_i += 1
        value = draw(st.integers(lo_i, min(hi_i, lo_i + 10_000)))
        form = draw(st.sampled_from(["int", "int", "float", "str"]))
        if form == "float":
            return float(value)
        return draw(st.sampled_from([str(value), f"{value:.15e}"])) if form == "str" else value
    exclude_min = m["exclusive_minimum"] is not None
    if f.name == "restitution":
        lo, exclude_min = MIN_RESTITUTION, False
    elif exclude_min and lo == 0.0:
        lo, exclude_min = MIN_POSITIVE, False
    value = draw(st.floats(
        min_value=lo if lo is not None else -1e12, max_value=hi if hi is not None else 1e12,
        exclude_min=exclude_min, exclude_max=m["exclusive_maximum"] is not None,
        allow_nan=False, allow_infinity=False))
    form = draw(st.sampled_from(["float", "float", "int", "str"]))
    if form == "int" and value.is_integer() and abs(value) < INT_LIMIT:
        return int(value)
    if form == "str":
        return draw(st.sampled_from([repr(value), f"{value:e}"]))
    return value


def _out_of_range(f, draw):
    """A value of the right type outside f's bounds, or None if f has no bounds."""
    m, kind = f.metadata, _kind(f)
    if m["enum"] is not None:
        return draw(st.text(min_size=1, max_size=12).filter(lambda s: s not in m["enum"]))
    below = m["minimum"] if m["minimum"] is not None else m["exclusive_minimum"]
    above = m["maximum"] if m["maximum"] is not None else m["exclusive_maximum"]
    sides = [s for s, b in (("below", below), ("above", above)) if b is not None]
    if not sides:
        return None
    side = draw(st.sampled_from(sides))
    if kind == "int":
        if side == "below":
            top = below - 1 if m["exclusive_minimum"] is None else below
            return draw(st.integers(-INT_LIMIT, math.floor(top)))
        bottom = above + 1 if m["exclusive_maximum"] is None else above
        return draw(st.integers(math.ceil(bottom), INT_LIMIT))
    if side == "below":
        return draw(st.floats(max_value=below, exclude_max=m["minimum"] is not None,
                              min_value=-1e300, allow_nan=False))
    return draw(st.floats(min_value=above, exclude_min=m["maximum"] is not None,
                          max_value=1e300, allow_nan=False))


WRONG_CONTAINERS = st.one_of(st.booleans(), st.lists(st.integers(), max_size=2),
                             st.dictionaries(st.text(max_size=3), st.integers(), max_size=1))
NOT_NUMBERS = st.sampled_from(["", "abc", "stiff", "1e5x", "one"])


def _wrong_type(f, draw):
    """A value whose type f does not accept."""
    kind = _kind(f)
    candidates = [WRONG_CONTAINERS] if kind == "str" else [WRONG_CONTAINERS, NOT_NUMBERS]
    if kind != "float | None":
        candidates.append(st.none())
    if kind == "int":  # a number with a fractional part is no int, in any notation
        candidates += [st.integers(-10**6, 10**6).map(lambda i: i + 0.5),
                       st.sampled_from(["2.5", "1.5e0", 2.25, 1999.5])]
    if kind in ("float", "float | None"):  # a non-finite number is not a value
        candidates.append(st.sampled_from([math.nan, math.inf, -math.inf, "nan", "inf"]))
    if kind == "str":
        candidates.append(st.integers())
    return draw(st.one_of(candidates))


@composite
def tone(draw, valid=False):
    """(tone as given, kind): kind None for a valid tone, "type" when from_dict's parsing
    refuses it, "cross" when the cross-field checks do."""
    valid_values = {"direction": st.sampled_from(TONE_DIRECTIONS),
                    "amplitude": st.floats(0.0, 10.0),
                    "angular_frequency": st.floats(0.01, 100.0)}
    keys = draw(st.sets(st.sampled_from(sorted(valid_values))))  # the others: defaults
    values, kind = {key: draw(valid_values[key]) for key in keys}, None
    mutation = None if valid else draw(st.sampled_from(
        [None, None, None, "direction", "number", "unknown", "negative", "not_finite"]))
    if mutation == "direction":
        values["direction"] = draw(st.one_of(st.sampled_from(["y", "X", "", None]),
                                             st.integers()))
        kind = "type"
    elif mutation == "number":
        key = draw(st.sampled_from(["amplitude", "angular_frequency"]))
        values[key] = draw(st.one_of(st.booleans(), st.none(), st.text(max_size=4)))
        kind = "type"
    elif mutation == "unknown":
        values[draw(st.sampled_from(["amp", "frequency", "phase", "omega"]))] = 1.0
        kind = "type"
    elif mutation == "negative":
        key = draw(st.sampled_from(["amplitude", "angular_frequency"]))
        values[key] = -draw(st.floats(0.001, 1e6))
        kind = "cross"
    elif mutation == "not_finite":
        key = draw(st.sampled_from(["amplitude", "angular_frequency"]))
        values[key] = draw(st.sampled_from([math.nan, math.inf]))
        kind = "cross"
    return values, kind


@composite
def forcing_value(draw, clean=False):
    """(value, kind) for the forcing field, kind as for a field (None, "type", "cross");
    clean: valid tones only."""
    if clean:
        return [draw(tone(valid=True))[0] for _ in range(draw(st.integers(0, 3)))], None
    choice = draw(st.sampled_from(["tones", "tones", "one_mapping", "not_a_list",
                                   "not_a_mapping"]))
    if choice == "not_a_list":
        return draw(st.one_of(st.text(max_size=5), st.integers(), st.floats())), "type"
    if choice == "one_mapping":
        value, kind = draw(tone())
        return value, kind
    tones = draw(st.lists(tone(), max_size=3))
    value = [t for t, _ in tones]
    kinds = {k for _, k in tones}
    if choice == "not_a_mapping":
        value.insert(draw(st.integers(0, len(value))), draw(st.one_of(st.integers(),
                                                                      st.text(max_size=3))))
        kinds.add("type")
    return value, "type" if "type" in kinds else "cross" if "cross" in kinds else None


def _misspelt(draw, name):
    """(a misspelling of `name` that is no field, kind of edit)."""
    edit = draw(st.sampled_from(["delete", "double", "swap", "case"]))
    i = draw(st.integers(0, len(name) - 1))
    if edit == "delete":
        out = name[:i] + name[i + 1:]
    elif edit == "double":
        out = name[:i] + name[i] + name[i:]
    elif edit == "swap" and len(name) > 1:
        i = min(i, len(name) - 2)
        out = name[:i] + name[i + 1] + name[i] + name[i + 2:]
    else:
        out = name[:i] + name[i].swapcase() + name[i + 1:]
    return out, edit


@composite
def run_configs(draw):
    """(values given to from_dict, {key: kind of defect}); kinds: "unknown" and "type"
    (refused while parsing), "range" (refused by the bounds), "cross" (forcing tones refused
    by the cross-field checks), "misspelt" (an unknown key one edit from a field)."""
    values, defects = {}, {}
    names = draw(st.lists(st.sampled_from(sorted(FIELDS)), unique=True, max_size=10))
    clean = draw(st.booleans())  # half of the configs hold valid values only
    for name in names:
        f = FIELDS[name]
        if name == "forcing":
            values[name], kind = draw(forcing_value(clean))
            if kind:
                defects[name] = kind
            continue
        if name in ("cell_length", "dt") and draw(st.booleans()):
            values[name] = None
            continue
        if name == "start_from":  # a path; valid here is None (no run file to start from)
            if clean or draw(st.booleans()):
                values[name] = None
            else:
                values[name] = draw(st.one_of(WRONG_CONTAINERS, st.integers()))
                defects[name] = "type"
            continue
        mode = "valid" if clean else draw(st.sampled_from(["valid", "range", "type"]))
        value = _out_of_range(f, draw) if mode == "range" else None
        if mode == "range" and value is not None:
            defects[name] = "range"
        elif mode == "type":
            value = _wrong_type(f, draw)
            defects[name] = "type"
        else:
            value = _in_range(f, draw)
        values[name] = value
    for _ in range(0 if clean else draw(st.integers(0, 2))):
        if draw(st.booleans()):
            key, edit = _misspelt(draw, draw(st.sampled_from(sorted(FIELDS))))
            kind = "misspelt" if edit in ("delete", "double") and len(key) >= 2 else "unknown"
        else:
            key = draw(st.one_of(st.text(max_size=15), st.integers(), st.none()))
            kind = "unknown"
        if key in FIELDS or key in values:
            continue
        values[key] = draw(st.one_of(st.integers(), st.floats(), st.text(max_size=4)))
        defects[key] = kind
    return values, defects


def _names(problem: str, key) -> bool:
    """Does this problem line name `key` as its subject ("key: ..." or "key[i]...")?"""
    return problem.startswith(f"{key}:") or problem.startswith(f"{key}[")


def _coerced(f, value):
    """The value RunConfig holds for an accepted given value (numbers as floats, or ints
    where an int belongs)."""
    if value is None or _kind(f) == "str":
        return value
    return int(float(value)) if _kind(f) == "int" else float(value)


# ---------------------------------------------------------------------- property 1
@settings(parent=PROFILE, max_examples=1200 * SCALE)
@given(run_configs())
def test_every_config_is_refused_naming_the_key_or_accepted(generated):
    values, defects = generated
    try:
        cfg = RunConfig.from_dict(values)
    except ConfigError as err:
        problems = err.problems
        assert problems and str(err), "a ConfigError says what is wrong"
        parsing = [k for k, d in defects.items() if d in ("unknown", "misspelt", "type")]
        ranges = [k for k, d in defects.items() if d == "range"]
        # Unknown keys and wrong types are reported together, before any bound, and bounds
        # before the cross-field checks: each offending key of the first stage that has
        # one is named by a problem line of its own.
        for key in parsing or ranges:
            assert any(_names(p, key) for p in problems), (key, problems)
        for key in parsing:
            if defects[key] == "misspelt":
                line = next(p for p in problems if _names(p, key))
                assert "did you mean" in line, line
        # Every problem's subject is a key given, or a field (a cross-field check names
        # the field to change, e.g. n_grains for a cell too short).
        for p in problems:
            assert any(_names(p, k) for k in [*FIELDS, *values]), p
        event("refused: " + ("unknown key or type" if parsing else "bound" if ranges
                             else "cross-field check"))
        return
    event("accepted")
    assert not defects, f"accepted despite {defects}: {values!r}"
    assert RunConfig.from_dict(cfg.to_dict()) == cfg
    for key, value in values.items():
        if key != "forcing":
            assert getattr(cfg, key) == _coerced(FIELDS[key], value), key
    assert 0 < cfg.time_step <= MAX_DT_FRACTION * cfg.contact_duration * (1 + 1e-12)


@pytest.mark.parametrize("value", [[], "phi: 0.78", 0.78, None, [("phi", 0.78)]])
def test_a_config_that_is_not_a_mapping_is_refused(value):
    with pytest.raises(ConfigError, match="must be a mapping"):
        RunConfig.from_dict(value)


def test_huge_integer_for_a_float_field_is_a_config_error():
    with pytest.raises(ConfigError, match="^invalid run configuration:\n  - kn:"):
        RunConfig.from_dict({"kn": 10**400})


def test_tiny_restitution_with_explicit_dt_is_a_config_error():
    try:
        RunConfig.from_dict({"restitution": 1e-30, "dt": 1e-6})
    except ConfigError as err:
        assert any(_names(p, "restitution") for p in err.problems)
        return
    pytest.fail("accepted a restitution no contact law can return")


def test_dt_fraction_that_underflows_the_time_step_is_refused():
    try:
        cfg = RunConfig.from_dict({"dt_fraction": 5e-324})
    except ConfigError as err:
        assert any(_names(p, "dt_fraction") for p in err.problems)
        return
    assert cfg.time_step > 0.0


def test_diameter_that_underflows_the_grain_mass_is_refused():
    try:
        cfg = RunConfig.from_dict({"diameter_min": 5e-324})
    except ConfigError as err:
        assert any(_names(p, "diameter_min") for p in err.problems)
        return
    assert cfg.contact_duration > 0.0


# ---------------------------------------------------------------------- property 2
@composite
def small_cells(draw):
    """Valid configs of small, short runs: 100-200 grains in a gap of 10-12 d, a fraction of
    a strain per phase, stiff enough grains for the packings drawn (kappa_n >~ 1e2 at the
    highest phi), with or without forcing tones. (Narrower gaps at low phi are accepted and
    then refused by the packing: test_accepted_narrow_gap_is_prepared below.)"""
    d_min = draw(st.floats(0.4, 1.0))
    d_max = draw(st.floats(d_min, 1.6))
    wall = draw(st.floats(0.5, 1.2))
    tones = draw(st.lists(st.fixed_dictionaries({
        "direction": st.sampled_from(TONE_DIRECTIONS),
        "amplitude": st.floats(0.0, 0.5),
        "angular_frequency": st.floats(0.5, 20.0)}), max_size=2))
    values = {
        "seed": draw(st.integers(0, 2**31)),
        "n_grains": draw(st.integers(100, 200)),
        "gap_height": draw(st.floats(10.0, 12.0)),
        "phi": draw(st.floats(0.65, 0.78)),
        "diameter_min": d_min, "diameter_max": d_max, "wall_grain_diameter": wall,
        "diameter_distribution": draw(st.sampled_from(["uniform", "uniform_area"])),
        "kn": draw(st.floats(1e4, 2e5)),
        "kt_ratio": draw(st.floats(0.0, 2.0)),
        "restitution": draw(st.floats(0.05, 1.0)),
        "friction": draw(st.floats(0.0, 1.0)),
        "dt_fraction": draw(st.floats(0.01, MAX_DT_FRACTION)),
        "neighbour_skin": draw(st.floats(0.05, 0.5)),
        "shear_rate": draw(st.floats(0.5, 2.0)),
        "growth_strain": draw(st.floats(0.3, 0.6)),
        "transient_strain": draw(st.floats(0.0, 0.3)),
        "record_strain": draw(st.floats(0.02, 0.2)),
        "samples_per_strain": draw(st.floats(20.0, 200.0)),
        "n_modes": draw(st.integers(1, 4)),
        "profile_bin_width": draw(st.floats(0.5, 2.0)),
        "forcing": tones,
        "checkpoint_every_strain": 0.0,
    }
    return values


@settings(parent=PROFILE, max_examples=70 * SCALE)
@given(small_cells())
def test_accepted_small_cells_prepare_and_step(values):
    try:
        cfg = RunConfig.from_dict(values)
    except ConfigError as err:  # a cross-field check (e.g. a cell too short): refused,
        event("refused")        # naming a field
        assert all(any(_names(p, k) for k in FIELDS) for p in err.problems), err.problems
        return
    from granwaves.engine.advance import BlowUpError
    from granwaves.engine.run import simulate

    try:
        ds = simulate(cfg, progress=None)
    except BlowUpError as err:
        # the engine's own stop, naming dt against t_c: accepted configs at the edge of the
        # time step (e = 1 at dt_fraction 0.25 in a 100-grain cell) may meet it
        event("accepted, stopped by the blow-up check")
        assert "dt =" in str(err) and "t_c" in str(err), str(err)
        return
    event("accepted and stepped")
    n_samples = max(1, round(cfg.record_strain * cfg.samples_per_strain))
    assert ds.sizes["time"] == n_samples
    assert ds.sizes["mode"] == cfg.n_modes and ds.sizes["tone"] == len(cfg.forcing)
    assert ds.attrs["n_steps"] > 0
    for name in ("u_hat_x", "u_hat_z", "pressure", "kinetic_energy", "grain_x", "grain_z"):
        assert np.all(np.isfinite(ds[name].values)), name
    z = ds["grain_z"].values
    assert np.all((z > 0.0) & (z < cfg.gap_height)), "grains stay between the wall lines"


@pytest.mark.xfail(raises=ConfigError, strict=True,
                   reason="defect: from_dict checks the cell length against n_grains with "
                          "L = area / (phi H), the packing's first guess subtracts a wall "
                          "depletion of ~3 wall grains per wall at phi 0.5, so a 5 d gap is "
                          "accepted and then refused with a negative cell length")
def test_accepted_narrow_gap_is_prepared():
    from granwaves.engine.run import simulate

    values = {"n_grains": 50, "gap_height": 5.0, "phi": 0.5, "diameter_min": 1.0,
              "diameter_max": 1.0, "growth_strain": 0.05, "transient_strain": 0.0,
              "record_strain": 0.01, "checkpoint_every_strain": 0.0}
    try:
        cfg = RunConfig.from_dict(values)
    except ConfigError:
        return  # refused up front: fixed that way
    simulate(cfg, progress=None)
