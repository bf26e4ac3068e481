"""Pooling replicas of one condition, on synthetic ensembles with a known true value.

Each ensemble: R replicas whose true values scatter between runs by tau around the truth
(the packing-to-packing scatter of the DEM base state), each measured with a within-run
error sigma and reporting a block standard error with 3 dof (4 blocks), as the runs do.
"""

import math

import numpy as np
import pytest

from granwaves.analysis.pooling import FIXED, RANDOM, SINGLE, pool_replicas
from granwaves.analysis.series import AnalysisError

N_ENSEMBLES = 1000
TRUTH = 10.0
BLOCK_DOF = 3


def ensembles(rng, n_replicas, between_sd, within_sd, block_dof=BLOCK_DOF, unequal=False):
    pooled = []
    for _ in range(N_ENSEMBLES):
        sigma = within_sd * (np.exp(rng.uniform(-0.7, 0.7, n_replicas)) if unequal
                             else np.ones(n_replicas))
        true_values = TRUTH + between_sd * rng.standard_normal(n_replicas)
        values = true_values + sigma * rng.standard_normal(n_replicas)
        reported = sigma * np.sqrt(rng.chisquare(block_dof, n_replicas) / block_dof)
        pooled.append(pool_replicas(values, reported, within_dof=block_dof))
    return pooled


def coverage(pooled):
    return float(np.mean([p.ci_low <= TRUTH <= p.ci_high for p in pooled]))


@pytest.mark.parametrize("n_replicas, unequal", [(3, False), (3, True), (4, False)])
def test_scatter_between_packings_is_covered(n_replicas, unequal):
    """P scatters ~7 % between packings, its within-run error is ~1-2 %: the pooled 95 %
    interval must hold the scatter that no single run sees."""
    rng = np.random.default_rng(10 + n_replicas + unequal)
    pooled = ensembles(rng, n_replicas, between_sd=0.07 * TRUTH, within_sd=0.015 * TRUTH,
                       unequal=unequal)
    cover = coverage(pooled)
    assert 0.88 <= cover <= 0.99, cover
    assert np.mean([p.method == RANDOM for p in pooled]) > 0.9
    # the within-run errors alone would cover far less
    within = np.mean([abs(p.value - TRUTH) <= 1.96 * p.within_stderr for p in pooled])
    assert within < 0.6
    # the scatter estimate is of the right size (tau estimates from 3-4 values are wide)
    assert 0.5 < np.median([p.between_sd for p in pooled]) / (0.07 * TRUTH) < 1.3


@pytest.mark.parametrize("between_over_within", [0.5, 1.0, 2.0])
def test_scatter_comparable_to_the_within_run_errors_is_covered(between_over_within):
    rng = np.random.default_rng(20)
    pooled = ensembles(rng, 3, between_sd=between_over_within * 0.1, within_sd=0.1,
                       unequal=True)
    assert 0.88 <= coverage(pooled) <= 0.99


def test_no_between_run_scatter_does_not_inflate_needlessly():
    """Exact within-run errors, no scatter: most ensembles keep the within-run error and its
    normal interval, and the coverage is not pushed towards 100 %."""
    rng = np.random.default_rng(30)
    pooled = ensembles(rng, 3, between_sd=0.0, within_sd=0.1, block_dof=10**9)
    pooled_exact = [pool_replicas(p_values, np.full(3, 0.1))
                    for p_values in (TRUTH + 0.1 * rng.standard_normal((N_ENSEMBLES, 3)))]
    for group in (pooled, pooled_exact):
        cover = coverage(group)
        assert 0.93 <= cover <= 0.99, cover
        kept = np.mean([p.method == FIXED for p in group])
        assert 0.55 < kept < 0.72  # P(chi^2_2 <= 2) = 1 - exp(-1) = 0.63
        widths = np.array([(p.ci_high - p.ci_low) / (2 * 1.96 * 0.1 / math.sqrt(3))
                           for p in group])
        assert np.median(widths) == pytest.approx(1.0, abs=0.05)
    # with 3-dof block errors the interval is Student-t with the pooled (Satterthwaite) dof
    rng = np.random.default_rng(31)
    noisy = ensembles(rng, 3, between_sd=0.0, within_sd=0.1)
    assert 0.93 <= coverage(noisy) <= 0.99
    fixed = [p for p in noisy if p.method == FIXED]
    assert all(3 <= p.interval_dof <= 9 for p in fixed)


def test_exact_small_cases():
    same = pool_replicas([2.0, 2.0, 2.0], [0.1, 0.2, 0.2])
    assert same.method == FIXED and same.between_sd == 0.0
    # equal records: the pooled within-run variance (0.01 + 0.04 + 0.04) / 3 over 3 runs
    assert same.value == pytest.approx(2.0)
    assert same.stderr == pytest.approx(math.sqrt(0.03 / 3))
    assert same.max_weight == pytest.approx(1 / 3)
    assert same.ci_high - same.value == pytest.approx(1.959964 * same.stderr, rel=1e-6)
    # records of 2:1:1 weigh 2:1:1, and the within-run variance per record is pooled
    longer = pool_replicas([1.9, 2.1, 2.1], [0.1, 0.2, 0.2], within_dof=7,
                           record_lengths=[200.0, 100.0, 100.0])
    assert longer.max_weight == pytest.approx(0.5)
    assert longer.interval_dof == 21.0 and longer.method == FIXED
    assert longer.value == pytest.approx(2.0)
    # c = (0.01 * 1.5 + 0.04 * 0.75 + 0.04 * 0.75) / 3 per mean record: var = c / sum(L)
    assert longer.stderr == pytest.approx(math.sqrt(0.025 / 3))
    # replicas far apart with tiny errors: the sample scatter sets the error, t with 2 dof
    apart = pool_replicas([1.0, 2.0, 3.0], [1e-3, 1e-3, 1e-3])
    assert apart.method == RANDOM
    assert apart.value == pytest.approx(2.0)
    assert apart.stderr == pytest.approx(1.0 / math.sqrt(3), rel=1e-5)
    assert apart.between_sd == pytest.approx(1.0, rel=1e-5)
    assert apart.ci_high - apart.value == pytest.approx(4.302653 * apart.stderr, rel=1e-5)
    assert apart.birge_ratio == pytest.approx(1000.0, rel=1e-9)
    one = pool_replicas([5.0], [0.5], within_dof=3)
    assert one.method == SINGLE and math.isnan(one.birge_ratio)
    assert one.ci_high - one.value == pytest.approx(3.182446 * 0.5, rel=1e-6)


def test_bad_input_names_the_key():
    with pytest.raises(AnalysisError, match="stderrs"):
        pool_replicas([1.0, 2.0], [0.1, 0.0])
    with pytest.raises(AnalysisError, match="shapes"):
        pool_replicas([1.0, 2.0], [0.1])
    with pytest.raises(AnalysisError, match="values"):
        pool_replicas([1.0, np.nan], [0.1, 0.1])
    with pytest.raises(AnalysisError, match="within_dof"):
        pool_replicas([1.0, 2.0], [0.1, 0.1], within_dof=0)
    with pytest.raises(AnalysisError, match="record_lengths"):
        pool_replicas([1.0, 2.0], [0.1, 0.1], record_lengths=[1.0, 0.0])


def inverse_variance_interval(values, stderrs, dof):
    """The inverse-variance mean of the replicas with its within-run error: what a pooling
    whose weights hinge on the s_i gives where they agree (the reference the weights beat)."""
    w = 1 / np.asarray(stderrs) ** 2
    mean = np.sum(w * values) / w.sum()
    half = 2.365 * math.sqrt(1 / w.sum())  # t_{0.975, 7}
    return mean, half, w.max() / w.sum()


@pytest.mark.parametrize("between_over_within", [0.0, 1.0])
def test_one_replica_error_small_by_chance_keeps_the_coverage(between_over_within):
    """Three replicas of equal records with 7-dof errors (8 blocks), one of which came out
    5x too small: equal weights keep its value to a third of the pooled one and the 95 %
    interval covers; inverse-variance weights hand it ~96 % of the value and cover less."""
    rng = np.random.default_rng(40)
    sigma, dof = 0.1, 7
    inside, weights, inside_iv, weights_iv = [], [], [], []
    for _ in range(N_ENSEMBLES):
        true_values = TRUTH + between_over_within * sigma * rng.standard_normal(3)
        values = true_values + sigma * rng.standard_normal(3)
        reported = sigma * np.sqrt(rng.chisquare(dof, 3) / dof)
        reported[0] = sigma / 5
        p = pool_replicas(values, reported, within_dof=dof)
        inside.append(p.ci_low <= TRUTH <= p.ci_high)
        weights.append(p.max_weight)
        mean, half, top = inverse_variance_interval(values, reported, dof)
        inside_iv.append(abs(mean - TRUTH) <= half)
        weights_iv.append(top)
    assert 0.90 <= np.mean(inside) <= 0.995, np.mean(inside)
    assert np.allclose(weights, 1 / 3)
    assert np.median(weights_iv) > 0.9
    assert np.mean(inside_iv) < np.mean(inside) - 0.1, (np.mean(inside_iv), np.mean(inside))
