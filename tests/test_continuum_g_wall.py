"""g in the wall cell on the base-state model (continuum.g_wall), on synthetic forced responses
made by the base-state model at a known g with wall layers that lower the resonance by 10-20 %.
"""

import math

import numpy as np
import pytest

from granwaves.continuum import base_state as bs
from granwaves.continuum import g_fit, g_wall
from granwaves.continuum.rheology_law import ModelInputError, Rheology

# the published fit's rheology (rheology.nc)
LAW = Rheology(phi_c=0.8170038, a=0.4171196, b=0.3352903, mu_c=0.2844087, delta_mu=0.6275113,
               g=2.0)
PHI, GAP, DEPTH = 0.78, 40.0, 0.057
# the study's four three-tone series over omega_0, three replicas each
RATIOS = np.array([0.4, 0.97, 1.61, 0.55, 1.09, 1.83, 0.7, 1.21, 2.07, 0.84, 1.35, 2.35])
REL_ERR, PHASE_ERR = 0.05, 0.05  # forced.nc's lock-in errors at phi 0.78


@pytest.fixture(scope="module")
def layered():
    base = g_wall.layered_state(LAW, PHI, GAP, DEPTH)
    flat = g_wall.mode1_omega0(LAW, g_wall.layered_state(LAW, PHI, GAP, 0.0))
    omega0 = g_wall.mode1_omega0(LAW, base)
    omega = np.tile(RATIOS * omega0, 3)
    return base, flat, omega0, omega, g_wall.wall_cell_model(LAW, [base], [omega],
                                                              g_wall.Choice())


def _noisy(model, g, rng):
    chi = model(g)
    return (np.abs(chi) * np.exp(rng.normal(0, REL_ERR, chi.size)),
            np.angle(chi) + rng.normal(0, PHASE_ERR, chi.size))


def test_the_layers_lower_the_resonance_by_10_to_20_percent(layered):
    _, flat, omega0, _, _ = layered
    assert 0.80 <= omega0 / flat <= 0.90


def test_the_expansion_in_g_is_the_direct_solve(layered):
    base, _, _, omega, model = layered
    for g in (0.0, 0.4, 2.0, 9.0):
        chi = model(g)
        for j in (0, 7, 20):
            u = bs.projected_amplitude(LAW.replace(g=g), base, omega[j])[1]
            assert abs(chi[j]) == pytest.approx(abs(u), rel=1e-9)


def test_the_layered_template_is_flat_without_layers_and_follows_the_wall_position():
    flat = g_wall.layered_state(LAW, PHI, GAP, 0.0)
    assert np.allclose(flat.phi, PHI) and np.allclose(flat.shear_rate, 1.0)
    surface = g_wall.layered_state(LAW, PHI, GAP, DEPTH, wall_position="surface")
    assert surface.wall_bottom == g_wall.TEMPLATE_WALL_RADIUS
    assert surface.slip_length_bottom == pytest.approx(g_wall.TEMPLATE_SLIP_LENGTH
                                                       + g_wall.TEMPLATE_WALL_RADIUS)
    with pytest.raises(ModelInputError, match="depth"):
        g_wall.layered_state(LAW, PHI, GAP, 0.9)


def test_calibrated_template_returns_the_state_that_made_the_mode():
    """Depth and shear-rate rise from the mode's |omega| and Q (the carried base state's
    two numbers): those of the state that made them."""
    state = g_wall.layered_state(LAW, PHI, GAP, 0.04, rate_per_phi=14.0)
    omega0, quality = g_wall.mode1(LAW, state)
    template = g_wall.calibrate_template(LAW, PHI, GAP, omega0, quality)
    assert template.depth == pytest.approx(0.04, abs=2e-4)
    assert template.rate_per_phi == pytest.approx(14.0, rel=1e-2)
    assert template.mismatch < 1e-4
    alone = g_wall.calibrate_template(LAW, PHI, GAP, omega0)
    assert alone.rate_per_phi == g_wall.TEMPLATE_RATE_PER_PHI
    assert alone.omega0 == pytest.approx(omega0, rel=1e-4)
    with pytest.raises(ModelInputError, match="flat state"):
        g_wall.calibrate_depth(LAW, PHI, GAP, 2 * omega0)


def test_noiseless_response_gives_g_with_either_amplitude_choice(layered):
    *_, model = layered
    for g in (0.5, 2.0, 4.0):
        chi = model(g)
        for scale in g_wall.AMPLITUDE_SCALES:
            fit = g_wall.fit_g_wall(model, np.abs(chi), REL_ERR * np.abs(chi), np.angle(chi),
                                    np.full(chi.size, PHASE_ERR), scale)
            assert fit.g == pytest.approx(g, abs=1e-4)
            assert fit.goodness.chi2 < 1e-8
    fit = g_wall.fit_g_wall(model, 1.3 * np.abs(chi), REL_ERR * np.abs(chi), np.angle(chi),
                            np.full(chi.size, PHASE_ERR), "free")
    assert fit.amplitude_scale == pytest.approx(1.3, rel=1e-4)


N_TRIALS = 200


def test_wall_cell_fit_covers_g_in_at_least_90_percent_of_trials(layered):
    """Must-show: 200 synthetic series (36 tones, 5 % amplitude and 0.05 rad phase errors) made
    by the base-state model at g = 2 on a state whose layers lower mode 1 by 15 %: the wall-
    cell fit (amplitude fixed) holds g = 2 inside its 95 % interval in >= 90 % of them
    (measured: docs/continuum.md), and its mean is unbiased within 3 standard errors."""
    *_, model = layered
    rng = np.random.default_rng(27)
    hits, values = 0, []
    for _ in range(N_TRIALS):
        amp, phase = _noisy(model, 2.0, rng)
        fit = g_wall.fit_g_wall(model, amp, REL_ERR * amp, phase,
                                np.full(amp.size, PHASE_ERR))
        hits += fit.interval_95[0] <= 2.0 <= fit.interval_95[1]
        values.append(fit.g)
    assert hits / N_TRIALS >= 0.90
    assert abs(np.mean(values) - 2.0) < 3 * np.std(values) / math.sqrt(N_TRIALS)


def test_uniform_fit_with_rescalings_on_the_same_responses(layered):
    """The present fit (uniform model at phi_bulk, frequency scale s and reactive scale B) on
    the same kind of series: it absorbs the layers' shift into s and B, and its 95 % interval
    holds g = 2 in far fewer than 90 % of 40 trials (docs/continuum.md gives the full
    measurement); this pins that the comparison is not a tie."""
    *_, omega, model = layered
    rng = np.random.default_rng(28)
    table = g_fit.inverse_response(LAW, PHI, GAP, (0.99 * omega.min() / 2.0,
                                                   1.01 * omega.max() / 0.5))
    hits = 0
    for _ in range(40):
        amp, phase = _noisy(model, 2.0, rng)
        fit = g_fit.fit_g(table, omega, amp, REL_ERR * amp, phase,
                          np.full(amp.size, PHASE_ERR))
        hits += fit.interval_95[0] <= 2.0 <= fit.interval_95[1]
    assert hits / 40 < 0.8


def test_systematics_widen_the_interval_by_the_spread_over_choices():
    """fit_g_wall_cell on a one-run series: the nominal fit equals fit_g_wall on the nominal
    model, and the interval's ends move by the largest deviations of the other choices."""
    omega0 = g_wall.mode1_omega0(LAW, g_wall.layered_state(LAW, PHI, GAP, DEPTH))
    omega = RATIOS[:6] * omega0
    truth = g_wall.wall_cell_model(LAW, [g_wall.layered_state(LAW, PHI, GAP, DEPTH)], [omega],
                                   g_wall.Choice())
    chi = truth(2.0)
    series = g_wall.RunSeries(phi_bulk=(PHI,), omega=(omega,), amplitude=(np.abs(chi),),
                              amplitude_stderr=(REL_ERR * np.abs(chi),),
                              phase=(np.angle(chi),),
                              phase_stderr=(np.full(omega.size, PHASE_ERR),))

    def base_of(phi, choice):
        return g_wall.layered_state(LAW, phi, GAP, DEPTH, g_wall.TEMPLATE_DECAY_LENGTH,
                                    choice.wall_position)

    choices = g_wall.systematic_choices(0.001, template=False)
    result = g_wall.fit_g_wall_cell(LAW, series, base_of, choices)
    assert result.nominal.g == pytest.approx(2.0, abs=1e-4)
    deviations = np.array(list(result.by_choice.values())) - result.nominal.g
    assert len(result.by_choice) == len(choices) - 1
    assert result.systematic_low == pytest.approx(max(0.0, -deviations.min()))
    assert result.systematic_high == pytest.approx(max(0.0, deviations.max()))
    assert result.interval_95[1] == pytest.approx(result.nominal.interval_95[1]
                                                  + result.systematic_high)
    # the surface walls stiffen the cell (a shorter gap): the fit must move g to follow
    assert result.systematic_low + result.systematic_high > 0.05
