"""Checkpoints: the whole State (every array + progress) in one .npz, written atomically.

A run killed at any moment leaves either the previous checkpoint or the new one under the
checkpoint's name (granwaves.io.atomic_path: temporary file, fsync, rename), never a torn
file. The checkpoint also stores the resolved config, so a checkpoint of another run is
never resumed by mistake.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from granwaves.engine.state import State
from granwaves.io import atomic_path

_META = "__meta__"
_CONFIG = "__config__"


def save_checkpoint(state: State, config_json: str, path: str | os.PathLike) -> None:
    """Write state (arrays + meta) and the resolved config to `path` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **state.arrays, **{_META: np.array(json.dumps(state.meta)),
                                        _CONFIG: np.array(config_json)})


def load_checkpoint(path: str | os.PathLike, config_json: str) -> State | None:
    """The State saved at `path`, or None if there is none or it belongs to another config."""
    path = Path(path)
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as data:
        if str(data[_CONFIG]) != config_json:
            return None
        arrays = {k: data[k].copy() for k in data.files if k not in (_META, _CONFIG)}
        meta = json.loads(str(data[_META]))
    return State(arrays=arrays, meta=meta)
