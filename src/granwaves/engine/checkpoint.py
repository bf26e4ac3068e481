"""Checkpoints: the whole State (every record + progress) in one .npz, written atomically.

A run killed at any moment leaves either the previous checkpoint or the new one under the
checkpoint's name (granwaves.io.atomic_path: temporary file, fsync, rename), never a torn
file. Each array of a record is stored as "record.field" (e.g. "grains.pos"), each field of
Params and Counters as a 0-d array of the same name (float64, int64 or bool: exact). The
checkpoint also stores the resolved config and the state layout, so a checkpoint of another
run, or one written by an engine whose records meant something else, is never resumed by
mistake (the run starts over instead).
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

import numpy as np

from granwaves.engine.records import scalar_record
from granwaves.engine.state import ARRAY_RECORDS, SCALAR_RECORDS, STATE_LAYOUT, State
from granwaves.io import atomic_path

log = logging.getLogger("granwaves.engine")

_META = "__meta__"
_CONFIG = "__config__"
_LAYOUT = "__layout__"


def save_checkpoint(state: State, config_json: str, path: str | os.PathLike) -> None:
    """Write state (records + meta) and the resolved config to `path` atomically."""
    fields = {f"{name}.{key}": np.asarray(value)
              for name in (*ARRAY_RECORDS, *SCALAR_RECORDS)
              for key, value in getattr(state, name)._asdict().items()}
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **fields, **{_META: np.array(json.dumps(state.meta)),
                                  _CONFIG: np.array(config_json),
                                  _LAYOUT: np.array(STATE_LAYOUT)})


def load_checkpoint(path: str | os.PathLike, config_json: str) -> State | None:
    """The State saved at `path`, or None if there is none, it belongs to another config or
    it has another state layout (both logged as a warning: the run starts over)."""
    path = Path(path)
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as data:
        saved = str(data[_CONFIG])
        if saved != config_json:
            log.warning("checkpoint %s is of another config (%s): not resumed, the run starts "
                        "over", path, config_changes(saved, config_json))
            return None
        layout = int(data[_LAYOUT]) if _LAYOUT in data.files else 1
        if layout != STATE_LAYOUT:
            log.warning("checkpoint %s has state layout %d, this engine %d: not resumed, the "
                        "run starts over", path, layout, STATE_LAYOUT)
            return None
        records = {name: cls(**{key: data[f"{name}.{key}"].copy() for key in cls._fields})
                   for name, cls in ARRAY_RECORDS.items()}
        for name, cls in SCALAR_RECORDS.items():
            records[name] = scalar_record(cls, {key: data[f"{name}.{key}"][()]
                                                for key in cls._fields})
        meta = json.loads(str(data[_META]))
    return State(**records, meta=meta)


def config_changes(saved_json: str, config_json: str, most: int = 4) -> str:
    """The keys whose values differ between two resolved configs (JSON), e.g.
    'kn 100000.0 there, 200000.0 now', the first `most` of them."""
    saved, now = json.loads(saved_json), json.loads(config_json)
    keys = [k for k in sorted(set(saved) | set(now)) if saved.get(k) != now.get(k)]
    text = ", ".join(f"{k} {saved.get(k)!r} there, {now.get(k)!r} now" for k in keys[:most])
    more = f" and {len(keys) - most} more" if len(keys) > most else ""
    return (text + more) or "written differently"
