"""Checkpoints: the whole State (every array + progress) in one .npz, written atomically.

A run killed at any moment leaves either the previous checkpoint or the new one under the
checkpoint's name (granwaves.io.atomic_path: temporary file, fsync, rename), never a torn
file. The checkpoint also stores the resolved config and the state layout, so a checkpoint
of another run, or one written by an engine whose arrays meant something else, is never
resumed by mistake (the run starts over instead).
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

import numpy as np

from granwaves.engine.state import STATE_LAYOUT, State
from granwaves.io import atomic_path

log = logging.getLogger("granwaves.engine")

_META = "__meta__"
_CONFIG = "__config__"
_LAYOUT = "__layout__"


def save_checkpoint(state: State, config_json: str, path: str | os.PathLike) -> None:
    """Write state (arrays + meta) and the resolved config to `path` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **state.arrays, **{_META: np.array(json.dumps(state.meta)),
                                        _CONFIG: np.array(config_json),
                                        _LAYOUT: np.array(STATE_LAYOUT)})


def load_checkpoint(path: str | os.PathLike, config_json: str) -> State | None:
    """The State saved at `path`, or None if there is none, it belongs to another config or
    it has another state layout (logged: the run starts over)."""
    path = Path(path)
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as data:
        if str(data[_CONFIG]) != config_json:
            return None
        layout = int(data[_LAYOUT]) if _LAYOUT in data.files else 1
        if layout != STATE_LAYOUT:
            log.warning("checkpoint %s has state layout %d, this engine %d: not resumed, the "
                        "run starts over", path, layout, STATE_LAYOUT)
            return None
        arrays = {k: data[k].copy() for k in data.files
                  if k not in (_META, _CONFIG, _LAYOUT)}
        meta = json.loads(str(data[_META]))
    return State(arrays=arrays, meta=meta)
