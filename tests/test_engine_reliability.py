"""Reliability of a run (docs/engine.md, "Reliability"): kill and resume bit-identical, a
kill while a checkpoint is written, blow-up detection without output, reproducibility by
seed."""

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granwaves.cli import main as cli_main
from granwaves.config import RunConfig
from granwaves.engine.advance import BlowUpError
from granwaves.engine.checkpoint import load_checkpoint
from granwaves.engine.run import simulate
from granwaves.io import checkpoint_path

KILL_WAIT_S = 120.0  # longest wait for the first checkpoint of the killed run

SMALL = {"n_grains": 150, "gap_height": 12.0, "kn": 1.0e5, "growth_strain": 0.5,
         "transient_strain": 4.0, "record_strain": 4.0, "samples_per_strain": 20.0,
         "checkpoint_every_strain": 1.5, "seed": 7}


def _write_config(tmp_path: Path, **changes) -> Path:
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump({**SMALL, **changes}))
    return path


def _same_run(a: xr.Dataset, b: xr.Dataset) -> None:
    """Identical variables (bit for bit) and attributes, except the creation time."""
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    strip = lambda attrs: {k: v for k, v in attrs.items() if k != "created"}  # noqa: E731
    assert strip(a.attrs) == strip(b.attrs)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run, through the command line, in process."""
    tmp = tmp_path_factory.mktemp("ref")
    out = tmp / "ref.nc"
    assert cli_main(["simulate", str(_write_config(tmp)), "-o", str(out)]) == 0
    assert not checkpoint_path(out).exists()  # removed once the run file is written
    with xr.open_dataset(out) as ds:
        assert len(json.loads(ds.attrs["length_feedback"])) == 1  # resumes cover a correction
        return ds.load()


def _cli(config: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "granwaves.cli", "simulate", str(config), "-o", str(out),
            "--progress-every", "1000"]


def test_sigkill_then_rerun_resumes_bit_identical(tmp_path, reference):
    config, out = _write_config(tmp_path), tmp_path / "run.nc"
    ckpt = checkpoint_path(out)
    proc = subprocess.Popen(_cli(config, out), stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    while not ckpt.exists() and proc.poll() is None and time.monotonic() - t0 < KILL_WAIT_S:
        time.sleep(0.01)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists() and ckpt.exists()
    cfg = RunConfig.from_dict(SMALL)
    resumed_from = load_checkpoint(ckpt, cfg.to_json())
    # killed in the transient, before the L correction at strain 3 (growth 0.5 + 2.5)
    assert resumed_from is not None and resumed_from.meta["phase"] == "transient"
    assert resumed_from.meta["feedback"] == []
    subprocess.run(_cli(config, out), check=True, stderr=subprocess.DEVNULL)
    with xr.open_dataset(out) as ds:
        _same_run(ds.load(), reference)


_DIE_IN_SECOND_CHECKPOINT = textwrap.dedent("""
    import os, signal, sys
    import granwaves.engine.run as run
    from granwaves.cli import main
    from granwaves.io import atomic_path
    original, calls = run.save_checkpoint, []
    def dying(state, config_json, path):
        calls.append(1)
        if len(calls) == 2:  # killed half-way through writing the second checkpoint
            with atomic_path(path) as tmp:
                tmp.write_bytes(b"PK half a checkpoint")
                os.kill(os.getpid(), signal.SIGKILL)
        original(state, config_json, path)
    run.save_checkpoint = dying
    sys.exit(main(sys.argv[1:]))
""")


def test_kill_while_writing_checkpoint_keeps_previous_one(tmp_path, reference):
    config, out = _write_config(tmp_path), tmp_path / "run.nc"
    ckpt = checkpoint_path(out)
    r = subprocess.run([sys.executable, "-c", _DIE_IN_SECOND_CHECKPOINT, "simulate",
                        str(config), "-o", str(out)], stderr=subprocess.DEVNULL)
    assert r.returncode == -signal.SIGKILL
    assert list(tmp_path.glob(f".{ckpt.name}.*.tmp")), "the torn temporary file is left"
    first = load_checkpoint(ckpt, RunConfig.from_dict(SMALL).to_json())
    assert first is not None  # the previous (first) checkpoint is intact and usable
    subprocess.run(_cli(config, out), check=True, stderr=subprocess.DEVNULL)
    with xr.open_dataset(out) as ds:
        _same_run(ds.load(), reference)


# Where each blow-up must be caught, as (first, last + 1) steps from the schedule: a dt of
# ~1 t_c breaks the first contacts of the growth (the overlap is checked at every step); a
# forcing 1e4 times too strong, switched on with the transient, within one sample interval
# of its start (overlaps at every step, the kinetic energy at every sample).
@pytest.mark.parametrize("changes, cause, caught_within", [
    ({"dt": 2.0e-3}, "overlap", lambda s: (0, s.growth_steps)),  # validation bypassed
    ({"forcing": [{"direction": "z", "amplitude": 1.0e4, "angular_frequency": 3.0}]},
     "kinetic energy|overlap", lambda s: (s.growth_steps, s.growth_steps + s.n_sample)),
])
def test_blow_up_fails_fast_with_diagnostic_and_no_output(tmp_path, monkeypatch, changes,
                                                          cause, caught_within, capsys):
    from granwaves.engine.schedule import make_schedule

    monkeypatch.setattr(RunConfig, "validate", lambda self: None)
    config, out = _write_config(tmp_path, **changes), tmp_path / "run.nc"
    assert cli_main(["simulate", str(config), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert "blew up at step" in err and "strain" in err and "grain" in err
    first, end = caught_within(make_schedule(RunConfig.from_dict({**SMALL, **changes})))
    assert first <= int(re.search(r"blew up at step (\d+)", err).group(1)) < end
    assert re.search(cause, err) and "likely cause: dt" in err and "forcing" in err
    assert not out.exists()
    assert not list(tmp_path.glob("*.nc"))


def test_blow_up_raises_from_api(monkeypatch):
    monkeypatch.setattr(RunConfig, "validate", lambda self: None)
    cfg = RunConfig.from_dict({**SMALL, "dt": 2.0e-3})
    with pytest.raises(BlowUpError, match=r"blew up at step \d+ .*grains \d+ and \d+"):
        simulate(cfg, progress=None)


def test_same_seed_same_file_other_seed_differs(tmp_path, reference):
    again = tmp_path / "again.nc"
    assert cli_main(["simulate", str(_write_config(tmp_path)), "-o", str(again)]) == 0
    with xr.open_dataset(again) as ds:
        _same_run(ds.load(), reference)
    other = tmp_path / "other.nc"
    assert cli_main(["simulate", str(_write_config(tmp_path, seed=8)), "-o", str(other)]) == 0
    with xr.open_dataset(other) as ds:
        assert not np.array_equal(ds["pressure"].values, reference["pressure"].values)
        assert not np.array_equal(ds["grain_diameter"].values,
                                  reference["grain_diameter"].values)


def test_checkpoint_of_another_state_layout_is_not_resumed(tmp_path, monkeypatch, caplog):
    """A checkpoint written by an engine whose arrays meant something else (an older layout,
    e.g. per-grain neighbour slots) is ignored with a warning: the run starts over instead of
    reading its arrays with the wrong meaning."""
    from engine_states import hand_made

    from granwaves.engine import checkpoint

    cfg = RunConfig.from_dict(SMALL)
    state = hand_made(cfg, [2.0], [6.0], [1.0])
    path = tmp_path / "run.ckpt.npz"
    checkpoint.save_checkpoint(state, cfg.to_json(), path)
    assert load_checkpoint(path, cfg.to_json()) is not None
    monkeypatch.setattr(checkpoint, "STATE_LAYOUT", checkpoint.STATE_LAYOUT + 1)
    with caplog.at_level("WARNING", logger="granwaves.engine"):
        assert load_checkpoint(path, cfg.to_json()) is None
    assert "state layout" in caplog.text


def test_checkpoint_of_a_changed_config_is_discarded_with_a_warning_saying_why(tmp_path,
                                                                               caplog):
    from engine_states import hand_made

    from granwaves.engine import checkpoint

    cfg = RunConfig.from_dict(SMALL)
    path = tmp_path / "run.ckpt.npz"
    checkpoint.save_checkpoint(hand_made(cfg, [2.0], [6.0], [1.0]), cfg.to_json(), path)
    changed = cfg.replace(restitution=0.7)
    with caplog.at_level("WARNING", logger="granwaves.engine"):
        assert load_checkpoint(path, changed.to_json()) is None
    assert len(caplog.records) == 1
    assert (f"checkpoint {path} is of another config (restitution {cfg.restitution!r} there, "
            "0.7 now): not resumed, the run starts over") == caplog.records[0].getMessage()


def test_checkpoint_restores_every_record_field(tmp_path):
    """Every field of every record comes back equal, of the same dtype and shape (arrays) or
    the same Python type (Params, Counters: a changed type would compile the loop anew)."""
    from engine_states import sheared_state

    from granwaves.engine import checkpoint
    from granwaves.engine.state import ARRAY_RECORDS, SCALAR_RECORDS

    cfg, state = sheared_state()
    path = tmp_path / "run.ckpt.npz"
    checkpoint.save_checkpoint(state, cfg.to_json(), path)
    loaded = load_checkpoint(path, cfg.to_json())
    for name in ARRAY_RECORDS:
        for key, value in getattr(state, name)._asdict().items():
            back = getattr(getattr(loaded, name), key)
            assert back.dtype == value.dtype and back.shape == value.shape, (name, key)
            np.testing.assert_array_equal(back, value, err_msg=f"{name}.{key}")
    for name in SCALAR_RECORDS:
        for key, value in getattr(state, name)._asdict().items():
            back = getattr(getattr(loaded, name), key)
            assert type(back) is type(value) and back == value, (name, key, back, value)
    assert loaded.meta == state.meta


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder this process cannot write into: a mode-0555 folder, or, for root (whom the
    mode does not stop), /sys."""
    import tempfile

    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    for candidate in (folder, Path("/sys")):
        try:
            os.close((probe := tempfile.mkstemp(dir=candidate))[0])
            os.unlink(probe[1])
        except OSError:
            yield candidate
            break
    else:
        pytest.skip("no folder this process cannot write")
    folder.chmod(0o755)


def test_simulate_refuses_an_unwritable_output_in_one_line_before_stepping(tmp_path,
                                                                           read_only_folder):
    out = read_only_folder / "run.nc"
    t0 = time.monotonic()
    r = subprocess.run(_cli(_write_config(tmp_path), out), capture_output=True, text=True,
                       timeout=60)
    took = time.monotonic() - t0
    assert r.returncode == 2 and took < 20.0, (took, r.stderr)
    assert r.stderr.count("\n") == 1 and f"{out}: cannot be written" in r.stderr, r.stderr
    assert "start" not in r.stderr  # refused before the run started
    assert not out.exists() and not checkpoint_path(out).exists()


def test_simulate_refuses_an_existing_run_file_unless_told_to_overwrite(tmp_path, reference,
                                                                        capsys):
    config, out = _write_config(tmp_path), tmp_path / "run.nc"
    out.write_bytes(b"an earlier run")
    assert cli_main(["simulate", str(config), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{out}: exists" in err and "--overwrite" in err
    assert out.read_bytes() == b"an earlier run"
    assert cli_main(["simulate", str(config), "-o", str(out), "--overwrite"]) == 0
    with xr.open_dataset(out) as ds:
        _same_run(ds.load(), reference)
    assert cli_main(["simulate", str(config), "-o", str(tmp_path)]) == 2  # a folder
    assert f"{tmp_path}: is a folder" in capsys.readouterr().err
