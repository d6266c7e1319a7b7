"""Fits, exceedance probabilities, convergence and sensitivity against samples drawn from
known distributions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from dsm_bringup.sweep.risk import (
    FAMILIES,
    clopper_pearson,
    convergence,
    exceedance,
    fit_response,
    sensitivity,
)

# Members the fits can tell apart with 2000 samples: shapes away from the families' common
# limits (GEV shape 0 is Gumbel, lognorm's small s and Weibull's shape ~3.6 look normal).
KNOWN = {
    'norm': (10.0, 2.0),
    'lognorm': (0.5, 0.0, 3.0),
    'gumbel_r': (5.0, 1.5),
    'genextreme': (-0.2, 5.0, 2.0),
    'weibull_min': (1.5, 0.0, 2.0),
}


def draw(family: str, params: tuple[float, ...], n: int, seed: int) -> np.ndarray:
    return getattr(stats, family)(*params).rvs(n, random_state=np.random.default_rng(seed))


@pytest.mark.parametrize('family', FAMILIES)
def test_the_fit_chooses_the_family_drawn_from_and_its_parameters(family: str) -> None:
    true = KNOWN[family]
    report = fit_response(draw(family, true, 2000, seed=1))
    assert report.n == 2000 and report.adequate and not report.failures
    assert [c.family for c in report.candidates] == list(FAMILIES)
    passing = [c for c in report.candidates if c.ks_pvalue >= report.gof_level]
    assert report.best == min(passing, key=lambda c: c.aic)
    assert report.best.family == family
    scale = true[-1]
    assert report.best.params == pytest.approx(true, rel=0.1, abs=0.05 * scale)
    true_aic = -2 * np.sum(getattr(stats, family)(*true).logpdf(
        draw(family, true, 2000, seed=1)))
    assert report.best.aic <= true_aic + 2 * len(true)  # the MLE beats the true parameters


def test_a_gumbel_sample_chooses_gumbel_or_a_gev_of_shape_near_zero() -> None:
    for seed in range(3):
        best = fit_response(draw('gumbel_r', KNOWN['gumbel_r'], 2000, seed)).best
        assert best.family == 'gumbel_r' or (best.family == 'genextreme'
                                             and abs(best.params[0]) < 0.05)


def test_a_sample_no_family_fits_is_reported_inadequate() -> None:
    rng = np.random.default_rng(2)
    bimodal = np.concatenate([rng.normal(0, 1, 1000), rng.normal(10, 1, 1000)])
    report = fit_response(bimodal)
    assert not report.adequate
    assert all(c.ks_pvalue < 0.05 for c in report.candidates)
    assert report.best == min(report.candidates, key=lambda c: c.aic)


def test_the_bootstrap_ks_pvalue_accepts_the_true_family_and_rejects_a_wrong_one() -> None:
    x = draw('norm', KNOWN['norm'], 300, seed=3)
    report = fit_response(x, families=('norm', 'gumbel_r'), gof_resamples=99, seed=4)
    norm, gumbel = report.candidates
    assert norm.ks_pvalue > 0.05
    assert gumbel.ks_pvalue == pytest.approx(1 / 100)  # no resample as far as the data
    assert norm.ks_statistic == pytest.approx(stats.kstest(x, norm.distribution.cdf).statistic)
    # The known-parameter p-value of the same statistic is the larger, optimistic one.
    assert fit_response(x, families=('norm',)).candidates[0].ks_pvalue > norm.ks_pvalue


def test_weibull_is_skipped_for_samples_at_or_below_its_fixed_location() -> None:
    report = fit_response(draw('norm', (0.0, 1.0), 200, seed=5))
    assert 'weibull_min' in report.failures and 'location' in report.failures['weibull_min']
    assert 'weibull_min' not in [c.family for c in report.candidates]


@pytest.mark.parametrize(('samples', 'problem'), [
    (np.arange(9.0), 'too few'),
    (np.r_[np.arange(20.0), np.nan], 'non-finite'),
    (np.r_[np.arange(20.0), np.inf], 'non-finite'),
    (np.full(20, 3.0), 'constant'),
    (np.ones((4, 5)), 'one-dimensional'),
    ([], 'empty'),
])
def test_fitting_refuses_bad_samples_naming_the_problem(samples: np.ndarray,
                                                       problem: str) -> None:
    with pytest.raises(ValueError, match=problem):
        fit_response(samples)


def test_fitting_refuses_an_unknown_family() -> None:
    with pytest.raises(ValueError, match='families must be among'):
        fit_response(np.arange(20.0), families=('cauchy',))


@pytest.mark.parametrize(('k', 'n'), [(0, 7), (1, 10), (13, 500), (250, 500), (499, 500)])
def test_clopper_pearson_is_scipys_exact_binomial_interval(k: int, n: int) -> None:
    low, high = clopper_pearson(k, n, 0.9)
    ci = stats.binomtest(k, n).proportion_ci(0.9, method='exact')
    assert (float(low), float(high)) == pytest.approx((ci.low, ci.high), rel=1e-9, abs=1e-15)


def test_clopper_pearson_covers_every_probability_at_least_at_its_level() -> None:
    n = 200
    k = np.arange(n + 1)
    low, high = clopper_pearson(k, n, 0.95)
    for p in np.linspace(0.001, 0.999, 301):
        covered = (low <= p) & (p <= high)
        assert stats.binom.pmf(k[covered], n, p).sum() >= 0.95 - 1e-12


def test_zero_and_all_exceedances_have_the_closed_form_interval() -> None:
    x = draw('norm', KNOWN['norm'], 400, seed=6)
    fit = fit_response(x, families=('norm',))
    alpha = 0.05
    none = exceedance(x, x.max(), fit=fit, resamples=20)
    assert none.count == 0 and none.empirical.value == 0.0
    assert none.empirical.low == 0.0
    assert none.empirical.high == pytest.approx(1 - (alpha / 2) ** (1 / 400), rel=1e-12)
    every = exceedance(x, x.max() + 1.0, upper=False, fit=fit, resamples=20)
    assert every.count == 400 and every.empirical.high == 1.0
    assert every.empirical.low == pytest.approx((alpha / 2) ** (1 / 400), rel=1e-12)


def test_exceedance_counts_strictly_past_the_limit_on_the_asked_side() -> None:
    x = np.r_[np.arange(10.0), 5.0]
    fit = fit_response(x, families=('norm',))
    assert exceedance(x, 5.0, fit=fit, resamples=10).count == 4
    assert exceedance(x, 5.0, upper=False, fit=fit, resamples=10).count == 5
    below = exceedance(x, 5.0, upper=False, fit=fit, resamples=10)
    assert below.fitted.value == pytest.approx(stats.norm(*fit.best.params).cdf(5.0))


def test_the_intervals_of_the_exceedance_cover_the_known_probability() -> None:
    """200 samples of 500 from a normal: the exact binomial interval holds P(X > limit) at
    least 95 % of the time (93 % allows for the 200 repetitions); the percentile bootstrap,
    first-order accurate, 93 % (measured over 1500), so at least 90 % here."""
    limit = 1.6449  # P(X > limit) = 0.05 for the standard normal
    known = stats.norm.sf(limit)
    counted = fitted = 0
    repetitions = 200
    for seed in range(repetitions):
        x = draw('norm', (0.0, 1.0), 500, seed)
        result = exceedance(x, limit, fit=fit_response(x, families=('norm',)), seed=seed)
        counted += result.empirical.low <= known <= result.empirical.high
        fitted += result.fitted.low <= known <= result.fitted.high
    assert counted / repetitions >= 0.93
    assert fitted / repetitions >= 0.90


def test_the_bootstrap_interval_of_a_skewed_fit_covers_the_known_probability() -> None:
    limit = 12.0
    known = stats.gumbel_r(*KNOWN['gumbel_r']).sf(limit)
    repetitions = 40
    covered = sum(
        result.fitted.low <= known <= result.fitted.high
        for result in (exceedance(x, limit, fit=fit_response(x, families=('gumbel_r',)),
                                  resamples=100, seed=seed)
                       for seed, x in ((s, draw('gumbel_r', KNOWN['gumbel_r'], 500, 100 + s))
                                       for s in range(repetitions))))
    assert covered / repetitions >= 0.85  # 0.95 less three binomial standard errors


def test_exceedance_without_a_fit_fits_the_samples_and_is_reproducible() -> None:
    x = draw('gumbel_r', KNOWN['gumbel_r'], 300, seed=7)
    one = exceedance(x, 10.0, resamples=30, seed=1)
    assert one == exceedance(x, 10.0, resamples=30, seed=1)
    assert one.family == fit_response(x).best.family and one.resamples == 30
    assert one.fitted.low <= one.fitted.value <= one.fitted.high


def test_exceedance_refuses_bad_arguments() -> None:
    x = draw('norm', KNOWN['norm'], 100, seed=8)
    fit = fit_response(x, families=('norm',))
    with pytest.raises(ValueError, match='the fit was made of 100'):
        exceedance(x[:50], 12.0, fit=fit)
    with pytest.raises(ValueError, match='confidence'):
        exceedance(x, 12.0, fit=fit, confidence=1.0)
    with pytest.raises(ValueError, match='resamples'):
        exceedance(x, 12.0, fit=fit, resamples=0)
    with pytest.raises(ValueError, match='too few'):
        exceedance(x[:5], 12.0)


def test_convergence_follows_the_first_n_cases_on_a_geometric_grid() -> None:
    x = draw('norm', KNOWN['norm'], 1000, seed=9)
    result = convergence(x, 12.0, steps=12)
    n = result.n
    assert n[0] == 10 and n[-1] == 1000 and np.all(np.diff(n) > 0)
    ratios = n[1:] / n[:-1]
    assert ratios == pytest.approx(np.full(ratios.size, 100 ** (1 / 11)), rel=0.1)
    assert list(result.count) == [int(np.sum(x[:m] > 12.0)) for m in n]
    assert result.estimate == pytest.approx(result.count / n)
    low, high = clopper_pearson(result.count, n)
    assert result.low == pytest.approx(low) and result.high == pytest.approx(high)
    below = convergence(x, 8.0, upper=False)
    assert below.count[-1] == np.sum(x < 8.0)
    assert np.all(np.diff(result.high - result.low)[-5:] < 0)  # it narrows with n
    with pytest.raises(ValueError, match='non-finite'):
        convergence(np.r_[x, np.nan], 12.0)


def test_sensitivity_ranks_factors_by_their_effect() -> None:
    rng = np.random.default_rng(10)
    n = 500
    a, b, c = rng.normal(size=(3, n))
    y = 3 * a + 0.1 * b + 0.02 * rng.normal(size=n)
    result = sensitivity({'c': c, 'b': b, 'a': a}, y)
    assert [e.name for e in result.ranking] == ['a', 'b', 'c']
    effects = {e.name: e for e in result.ranking}
    assert effects['a'].p_value < 1e-6 and effects['b'].p_value < 1e-6
    assert effects['c'].p_value > 0.01
    assert result.r_squared > 0.95


def test_one_factors_srrc_is_its_spearman_correlation() -> None:
    rng = np.random.default_rng(11)
    a = rng.normal(size=60)
    y = np.exp(a) + rng.normal(size=60)
    result = sensitivity({'a': a}, y)
    rho = stats.spearmanr(a, y)
    assert result.ranking[0].srrc == pytest.approx(rho.statistic)
    assert result.ranking[0].p_value == pytest.approx(rho.pvalue)
    assert result.r_squared == pytest.approx(rho.statistic ** 2)


@pytest.mark.parametrize(('factors', 'response', 'problem'), [
    ({}, np.arange(10.0), 'no factors'),
    ({'a': np.arange(9.0)}, np.arange(10.0), "'a' has 9 values"),
    ({'a': np.ones(10)}, np.arange(10.0), "'a' is constant"),
    ({'a': np.arange(10.0)}, np.ones(10), 'response is constant'),
    ({'a': np.arange(3.0), 'b': np.arange(3.0) ** 2}, np.arange(3.0), 'too few'),
    ({'a': np.arange(10.0), 'b': 2 * np.arange(10.0)}, np.arange(10.0) ** 2, 'collinear'),
    ({'a': np.r_[np.arange(9.0), np.nan]}, np.arange(10.0), "factor 'a': 1 non-finite"),
])
def test_sensitivity_refuses_bad_input_naming_the_problem(factors: dict[str, np.ndarray],
                                                          response: np.ndarray,
                                                          problem: str) -> None:
    with pytest.raises(ValueError, match=problem):
        sensitivity(factors, response)
