"""The Lees-Edwards cell (cell: lees_edwards; docs/engine.md, "The Lees-Edwards cell"):
a pair across the sliding boundary is the same pair as inside the cell, momentum is
conserved, a resumed run is bit-identical, and the run file is the bulk's."""

import numpy as np
import pytest
from engine_states import hand_made

from granwaves.config import RunConfig
from granwaves.contract.run_file import RUN_COORDS, RUN_VARIABLES, WALL_CELL_ONLY
from granwaves.engine.advance import advance
from granwaves.engine.run import simulate

LE = {"cell": "lees_edwards", "kn": 1.0e5, "gap_height": 12.0, "shear_rate": 1.0,
      "neighbour_skin": 0.05}
FORCE_REL_TOL = 1e-9  # two placements of one pair: round-off of the translated coordinates
MOMENTUM_REL_TOL = 1e-12  # round-off, relative to sum m |v|


def _pair_series(cfg, x, z, vx, vz, offset, steps):
    """Forces and torques on both grains, and the pair's tangential history, after each
    step, and grain 0's height, of a two-grain Lees-Edwards state with the image offset `offset`, the pair list
    rebuilt at every step (each rebuild must find the pair's history)."""
    st = hand_made(cfg, x, z, [1.0, 1.1], vx=vx, vz=vz, length=10.0)
    st.counters = st.counters._replace(shift_top=offset)
    out, heights = [], []
    for _ in range(steps):
        st.counters = st.counters._replace(rebuild=True)
        advance(st, 1, cfg.shear_rate, cfg.contact_duration)
        n_pairs = st.pairs.nbr_start[2]
        out.append(np.concatenate([st.grains.force.ravel(), st.grains.torque,
                                   [st.pairs.hist[:n_pairs].sum()]]))
        heights.append(st.grains.pos[0, 1])
    return np.array(out), np.array(heights)


def test_a_pair_across_the_sliding_boundary_is_the_pair_inside_the_cell():
    """Grain 0 just below the top face, moving up through it, in contact with the image
    above of grain 1 (near the bottom, ghosted). The same two grains placed together in the
    middle of the cell (grain 1 where its image was, with the image's velocity) feel the
    same forces, torques and tangential history at every step: through the contact, the
    crossing of the top face by grain 0 (which re-enters at the bottom, turning the ghost
    pair into a free pair) and the rebuild at every step."""
    cfg = RunConfig.from_dict({**LE, "dt_fraction": 0.01})  # ~100 steps of contact
    lz, gdot, offset = cfg.gap_height, cfg.shear_rate, 3.7
    z0, dx = lz - 2e-5, -0.3
    dz = np.sqrt((1.05 - 0.002) ** 2 - dx * dx)  # overlapping by 0.002 d, approaching
    x_img = 2.3 + dx
    args = dict(vz=[0.2, -0.2], offset=offset, steps=300)
    across, z_across = _pair_series(cfg, x=[2.3, x_img - offset], z=[z0, z0 + dz - lz],
                              vx=[0.0, 0.3 - gdot * lz], **args)
    inside, _ = _pair_series(cfg, x=[2.3, x_img], z=[z0 - lz / 2, z0 + dz - lz / 2],
                             vx=[0.0, 0.3], **args)
    touching = np.abs(inside[:, 1]) > 0
    assert touching[:60].all() and touching.sum() < 300  # a whole contact, past the crossing
    assert np.abs(inside[:, -1]).max() > 1e-6  # with a tangential history
    scale = np.abs(inside).max(axis=0)  # per column: force x, z of each, torques, history
    worst = (np.abs(across - inside) / scale).max()
    assert worst < FORCE_REL_TOL, worst
    # grain 0 crossed the top face, re-entered at the bottom, and went back the same way
    assert (z_across < lz / 2).any() and z_across[-1] > lz / 2


def _dense_le_state(seed=1):
    rng = np.random.default_rng(seed)
    # a triangular lattice whose rows alternate across the sliding faces too (offset 0)
    cfg = RunConfig.from_dict({**LE, "gap_height": 14.0 * 0.99 * np.sqrt(3) / 2,
                               "phi": 0.8, "n_grains": 168})
    ix, iz = np.meshgrid(np.arange(12), np.arange(14))
    x = (ix + 0.5 * (iz % 2)).ravel() * 0.99
    z = 0.02 + iz.ravel() * 0.99 * np.sqrt(3) / 2  # the bottom row at the face
    d = rng.uniform(0.95, 1.05, x.size)
    st = hand_made(cfg, x, z, d, vx=rng.normal(0, 1, x.size) + cfg.shear_rate * (
        z - 0.5 * cfg.gap_height), vz=rng.normal(0, 1, x.size), length=12 * 0.99)
    return cfg, st


def test_momentum_is_conserved_but_for_the_boundary_jumps():
    """Overlapping disks across every face of the cell: the forces sum to zero at every
    step (the ghosts' forces go back to their grains), so p_z is conserved to round-off and
    p_x changes only by m gamma_dot L_z per crossing of the sliding faces."""
    cfg, st = _dense_le_state()
    g = st.grains
    lz, gdot = cfg.gap_height, cfg.shear_rate
    scale = (g.mass[:, None] * np.abs(g.vel)).sum()
    p0 = (g.mass[:, None] * g.vel).sum(axis=0)
    jumps = 0.0
    z_prev = g.pos[:, 1].copy()
    for _ in range(600):
        advance(st, 10, cfg.shear_rate, cfg.contact_duration)
        assert np.abs(g.force.sum(axis=0)).max() < 1e-9 * np.abs(g.force).sum()
        # +1: re-entered at the top (from below the bottom face), v_x + gamma_dot L_z
        crossed = np.round((g.pos[:, 1] - z_prev) / lz)
        jumps += float((g.mass * crossed).sum()) * gdot * lz
        z_prev = g.pos[:, 1].copy()
    p1 = (g.mass[:, None] * g.vel).sum(axis=0)
    assert abs(p1[1] - p0[1]) < MOMENTUM_REL_TOL * scale
    assert abs(p1[0] - p0[0] - jumps) < 1e-9 * scale
    assert jumps != 0.0  # grains did cross
    assert st.counters.n_ghost > 0 and np.all(st.record.wall_force == 0.0)


SMALL_RUN = {"cell": "lees_edwards", "n_grains": 200, "gap_height": 20.0, "kn": 1.0e5,
             "phi": 0.78, "growth_strain": 0.5, "transient_strain": 3.0, "record_strain": 3.0,
             "samples_per_strain": 20.0, "checkpoint_every_strain": 1.0, "seed": 5,
             "n_modes": 3}


@pytest.fixture(scope="module")
def le_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("le")
    return simulate(RunConfig.from_dict(SMALL_RUN), progress=None), tmp


def test_the_run_file_is_the_bulk_s(le_run):
    """No wall variables; the projections on sin and cos and of the density; the stresses of
    the whole cell; phi the global phi; the flow linear across the whole cell."""
    ds, _ = le_run
    assert ds.attrs["cell"] == "lees_edwards"
    for name in RUN_VARIABLES:
        if name in RUN_COORDS:
            continue
        assert (name in ds) != (name in WALL_CELL_ONLY), name
    np.testing.assert_array_equal(ds["pressure"].values, -ds["bulk_stress_zz"].values)
    assert ds.attrs["phi_bulk"] == pytest.approx(SMALL_RUN["phi"], abs=1e-12)
    assert 0.2 < ds.attrs["mu"] < 0.6 and ds.attrs["pressure"] > 0
    z, u = ds["z"].values, ds["u_x_profile"].values
    slope, icpt = np.polyfit(z, u, 1)
    assert slope == pytest.approx(SMALL_RUN.get("shear_rate", 1.0), rel=0.15)
    assert np.abs(u - (slope * z + icpt)).max() < 0.1 * SMALL_RUN["gap_height"]
    assert ds["u_hat_z_cos"].dims == ("mode", "time") and ds.sizes["mode"] == 3
    assert np.all(np.abs(ds["density_hat_cos"].values) < 1.0)


def test_a_killed_run_resumes_bit_identical_across_crossings(tmp_path, le_run, monkeypatch):
    """A run stopped mid-transient (grains have crossed the sliding faces since its last
    checkpoint, and before it) and resumed from that checkpoint ends with the same run
    file, bit for bit."""
    import granwaves.engine.run as run_module

    ds_ref, _ = le_run
    cfg = RunConfig.from_dict(SMALL_RUN)
    ckpt = tmp_path / "run.ckpt"
    real_advance = run_module.advance

    def dying(state, *args):
        strain = state.meta["phase_step"] * cfg.time_step * cfg.shear_rate
        if state.meta["phase"] == "transient" and strain > 1.5:  # after its first checkpoint
            raise KeyboardInterrupt  # the kill
        real_advance(state, *args)

    monkeypatch.setattr(run_module, "advance", dying)
    with pytest.raises(KeyboardInterrupt):
        simulate(cfg, checkpoint=str(ckpt), progress=None)
    monkeypatch.setattr(run_module, "advance", real_advance)
    assert ckpt.exists()
    resumed = simulate(cfg, checkpoint=str(ckpt), progress=None)
    assert set(resumed.data_vars) == set(ds_ref.data_vars)
    for name in ds_ref.variables:
        np.testing.assert_array_equal(resumed[name].values, ds_ref[name].values, err_msg=name)
