"""A run started from another run's final state (RunConfig.start_from).

A forced run probes the steady flow of its spontaneous reference: starting from the
reference's final grains, walls (or a Lees-Edwards cell's image offset) and cell
length, its transient only has to let the forcing
and the velocity fluctuations settle (a few strains), where a new packing at a fixed L must
first grow and form its wall layers (~50 strain). The run file's snapshot holds positions,
diameters and the walls' shifts, not velocities: they start on the nominal shear profile
(the fluctuations rebuild within a strain) and every contact starts without tangential
history.
"""

from __future__ import annotations

import math
from pathlib import Path

from granwaves.config import RunConfig
from granwaves.engine.ordering import sort_grains
from granwaves.engine.schedule import Schedule
from granwaves.engine.state import State, new_state, wall_layout
from granwaves.errors import ConfigError

#: Relative tolerance on the cell length and the gap between the config and the run file.
GEOMETRY_RTOL = 1e-9


def state_from_run_file(cfg: RunConfig, sched: Schedule, sort_cell: float) -> State:
    """A State of cfg at the start of its transient, made of the final state of the run
    file cfg.start_from (the same grains: n_grains, gap_height, cell_length must agree).
    sort_cell: band and cell width of the spatial sort [d]."""
    import xarray as xr

    path = Path(cfg.start_from)
    if cfg.cell_length is None:  # the cell is the file's: no feedback of L to schedule
        raise ConfigError([f"start_from: {str(path)!r} without cell_length; allowed: "
                           "cell_length = the final L of the run started from (its "
                           "cell_length attribute)"])
    if not path.is_file():
        raise ConfigError([f"start_from: {str(path)!r} is not a file; allowed: the run file "
                           "(run.nc) of a finished run"])
    try:
        with xr.open_dataset(path) as ds:
            names = ("grain_x", "grain_z", "grain_diameter",
                     *(() if cfg.lees_edwards else ("wall_x",)))
            snap = {k: ds[k].values.copy() for k in names}
            attrs = {k: float(ds.attrs[k]) for k in ("gap_height", "cell_length")}
            cell = str(ds.attrs.get("cell", "walls"))
            offset = float(ds.attrs.get("image_offset", 0.0))
    except (OSError, ValueError, KeyError) as err:
        raise ConfigError([f"start_from: {str(path)!r} is not a granwaves run file ({err}); "
                           "allowed: a run file as described in docs/run-file.md"]) from None
    problems = []
    if snap["grain_diameter"].size != cfg.n_grains:
        problems.append(f"start_from: {str(path)!r} holds {snap['grain_diameter'].size} "
                        f"grains; allowed: n_grains = {cfg.n_grains}")
    for key, value in (("gap_height", cfg.gap_height), ("cell_length", cfg.cell_length)):
        if not math.isclose(attrs[key], value, rel_tol=GEOMETRY_RTOL):
            problems.append(f"start_from: {str(path)!r} has {key} {attrs[key]!r}; allowed: "
                            f"the config's {key} = {value!r}")
    if cell != cfg.cell:
        problems.append(f"start_from: {str(path)!r} is a {cell} cell; allowed: the config's "
                        f"cell = {cfg.cell!r}")
    n_wall = 0 if cfg.lees_edwards else wall_layout(cfg.cell_length,
                                                    cfg.wall_grain_diameter)[0]
    if not problems and n_wall and snap["wall_x"].size != 2 * n_wall:
        problems.append(f"start_from: {str(path)!r} has {snap['wall_x'].size} wall grains; "
                        f"allowed: {2 * n_wall} (wall_grain_diameter "
                        f"{cfg.wall_grain_diameter!r})")
    if problems:
        raise ConfigError(problems)
    n = cfg.n_grains
    state = new_state(cfg, snap["grain_diameter"], cfg.cell_length, sched.n_samples,
                      sched.n_sample)
    g = state.grains
    g.pos[:n, 0], g.pos[:n, 1] = snap["grain_x"], snap["grain_z"]
    g.vel[:, 0] = cfg.shear_rate * (g.pos[:n, 1] - 0.5 * cfg.gap_height)
    if n_wall:
        g.pos[n:, 0] = snap["wall_x"]
        # each wall row moves rigidly: its shift from its first grain's place
        shift = (snap["wall_x"][[0, n_wall]] - g.wall_base[[0, n_wall]]) % cfg.cell_length
    else:  # the sliding images go on from where they were
        shift = (0.0, offset)
    state.counters = state.counters._replace(shift_bottom=float(shift[0]),
                                             shift_top=float(shift[1]))
    sort_grains(state, sort_cell)
    state.tones.amplitude[:] = [tone.amplitude for tone in cfg.forcing]
    state.meta = {"phase": "transient", "phase_step": 0, "feedback": [],
                  "started_from": str(path)}
    return state
