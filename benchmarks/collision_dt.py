"""Binary collisions at the study's time steps: restitution and contact duration.

    .venv/bin/python benchmarks/collision_dt.py           # Markdown table, ~1 min

For each dt_fraction (the time step as a fraction of the contact duration t_c of the lightest
pair, two grains of diameter_min = 0.5 d), head-on collisions through the engine's own step
loop of: the lightest pair (0.5 + 0.5 d), the heaviest pair (1.5 + 1.5 d) and the lightest
grain on a wall grain (0.5 d on 1 d; a wall grain has infinite mass). Each is run at
N_PHASES contact-start phases within a step (the damping force jumps at first touch, so one
collision's e depends on where in a step it starts); the table gives the mean and the
largest deviation of e over the phases, and the mean contact duration against the clamped
law's t_c (docs/model.md, "Contact law").
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from granwaves.binary_collision import contact_duration
from granwaves.config import RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.state import new_state

KN = 1.0e5
D_MIN, D_MAX, D_WALL = 0.5, 1.5, 1.0
PAIRS = {"lightest pair": (D_MIN, D_MIN, False), "heaviest pair": (D_MAX, D_MAX, False),
         "lightest grain on a wall grain": (D_MIN, D_WALL, True)}
N_PHASES = 8
DT_FRACTIONS = (0.02, 0.04, 0.06, 0.08, 0.12, 0.16, 0.25)


def collide(e: float, dt_fraction: float, d1: float, d2: float, wall: bool,
            phase: float) -> tuple[float, float, float, float]:
    """(measured e, measured t_c, clamped-law t_c, dt) of one head-on collision at approach
    speed 1, at the time step of a study with diameter_min = D_MIN and this dt_fraction."""
    cfg = RunConfig.from_dict({"kn": KN, "restitution": e, "dt_fraction": dt_fraction,
                               "diameter_min": D_MIN, "diameter_max": D_MAX,
                               "shear_rate": 1e-6, "gap_height": 40.0})
    dt = cfg.time_step
    m1, m2 = math.pi * d1**2 / 4, math.pi * d2**2 / 4
    t_c = contact_duration(KN, e, m1 if wall else m1 * m2 / (m1 + m2))
    gap = (3.0 + phase) * dt
    length = 20.0
    if wall:  # straight down onto the bottom wall grain at x = 0
        d = np.array([d1])
        x, z, v = [0.0], [0.5 * (d1 + D_WALL) + gap], (0.0, -1.0)
    else:
        d = np.array([d1, d2])
        x, z, v = [8.0, 8.0 + 0.5 * (d1 + d2) + gap], [20.0, 20.0], None
    st = new_state(cfg, d, length, n_samples=1, n_sample_steps=10**9)
    g = st.grains
    n = d.size
    g.pos[:n, 0] = np.asarray(x) % length
    g.pos[:n, 1] = z
    g.pos[n:, 0] = g.wall_base
    g.vel[:] = 0.0
    if wall:
        g.vel[0] = v
    else:
        g.vel[0, 0], g.vel[1, 0] = 0.5, -0.5
    st.meta = {"phase": "benchmark"}
    axis = 1 if wall else 0

    def v_rel() -> float:
        return -g.vel[0, 1] if wall else g.vel[0, 0] - g.vel[1, 0]

    v_before = v_rel()
    t_on = t_off = None
    for step in range(int(100 * t_c / dt) + 100):
        advance(st, 1, cfg.shear_rate, t_c)
        touching = g.force[0, axis] != 0.0
        if touching and t_on is None:
            t_on = step
        elif not touching and t_on is not None:
            t_off = step
            break
    if t_off is None:
        raise RuntimeError(f"contact never ended (dt_fraction {dt_fraction}, d {d1}, {d2})")
    advance(st, 5, cfg.shear_rate, t_c)
    return -v_rel() / v_before, (t_off - t_on) * dt, t_c, dt


def table(restitutions: tuple[float, ...]) -> str:
    lines = ["| e | dt_fraction | collision | steps per contact | mean e / e - 1 | "
             "max over phases abs(e / e - 1) | mean t_c / t_c - 1 |",
             "|---|---|---|---|---|---|---|"]
    for e in restitutions:
        for f in DT_FRACTIONS:
            for name, (d1, d2, wall) in PAIRS.items():
                runs = np.array([collide(e, f, d1, d2, wall, p / N_PHASES)
                                 for p in range(N_PHASES)])
                e_rel = runs[:, 0] / e - 1.0
                tc_rel = runs[:, 1].mean() / runs[0, 2] - 1.0
                lines.append(f"| {e:g} | {f:g} | {name} | {runs[0, 2] / runs[0, 3]:.1f} | "
                             f"{e_rel.mean():+.3f} | {np.abs(e_rel).max():.3f} | "
                             f"{tc_rel:+.3f} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--restitution", type=float, nargs="+", default=[0.5, 0.1, 0.9])
    args = parser.parse_args()
    print(table(tuple(args.restitution)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
