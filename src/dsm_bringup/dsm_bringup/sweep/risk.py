"""The statistics of a Monte Carlo risk study: distributions fitted to a response, the
probabilities that it exceeds a limit with their confidence intervals, the convergence of
those estimates with the number of cases, and the factors ranked by their influence.

Pure numpy and scipy.stats. The families are scipy's: ``norm``, ``lognorm``, ``gumbel_r``,
``genextreme`` (scipy's shape ``c`` is minus the usual GEV shape xi: ``c > 0`` has a bounded
upper tail) and ``weibull_min``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy import stats

if TYPE_CHECKING:  # scipy does not export the class of its frozen distributions
    from scipy.stats._distn_infrastructure import rv_continuous_frozen

FAMILIES = ('norm', 'lognorm', 'gumbel_r', 'genextreme', 'weibull_min')
FIXED_LOC = {'weibull_min': 0.0}  # family -> location held fixed in its fit (see mle)
MIN_SAMPLES = 10
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Candidate:
    """One family fitted by maximum likelihood, with its goodness of fit and AIC."""

    family: str
    params: tuple[float, ...]  # scipy's order: shapes, loc, scale
    log_likelihood: float
    aic: float
    ks_statistic: float
    ks_pvalue: float

    @property
    def distribution(self) -> rv_continuous_frozen:
        """The fitted distribution, frozen."""
        return getattr(stats, self.family)(*self.params)


@dataclass(frozen=True)
class FitReport:
    """Every candidate fitted to ``n`` samples, the chosen one, and the rule's inputs."""

    n: int
    candidates: tuple[Candidate, ...]
    failures: Mapping[str, str]  # family -> why it could not be fitted
    best: Candidate
    adequate: bool  # the best passes the KS test at ``gof_level``
    gof_level: float
    gof_resamples: int  # 0: KS p-values from the known-parameter distribution


@dataclass(frozen=True)
class Estimate:
    """A probability and its confidence interval."""

    value: float
    low: float
    high: float


@dataclass(frozen=True)
class Exceedance:
    """The probability that a response passes a limit: counted and from the fit."""

    limit: float
    upper: bool  # True: P(response > limit); False: P(response < limit)
    n: int
    count: int
    confidence: float
    empirical: Estimate  # count / n, Clopper-Pearson interval
    family: str
    fitted: Estimate  # the best fit's probability, parametric-bootstrap interval
    resamples: int


@dataclass(frozen=True)
class Convergence:
    """The empirical exceedance estimate of the first ``n`` cases, for growing ``n``."""

    limit: float
    upper: bool
    confidence: float
    n: npt.NDArray[np.int64]
    count: npt.NDArray[np.int64]
    estimate: FloatArray
    low: FloatArray
    high: FloatArray


@dataclass(frozen=True)
class FactorEffect:
    """One factor's standardised rank regression coefficient and its t-test p-value."""

    name: str
    srrc: float
    p_value: float


@dataclass(frozen=True)
class Sensitivity:
    """The factors by decreasing ``|srrc|``, and the R^2 of the rank regression."""

    ranking: tuple[FactorEffect, ...]
    r_squared: float


def as_samples(samples: npt.ArrayLike, what: str = 'samples') -> FloatArray:
    """``samples`` as a finite 1-D float array, or a ValueError naming the problem."""
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1:
        raise ValueError(f'{what}: must be one-dimensional, got shape {x.shape}')
    if x.size == 0:
        raise ValueError(f'{what}: empty')
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise ValueError(f'{what}: {bad.size} non-finite values (first at index {bad[0]})')
    return x


def fittable(samples: npt.ArrayLike) -> FloatArray:
    """``samples`` checked for fitting: at least MIN_SAMPLES finite values, not all equal."""
    x = as_samples(samples)
    if x.size < MIN_SAMPLES:
        raise ValueError(f'{x.size} samples are too few to fit a distribution '
                         f'(at least {MIN_SAMPLES})')
    if np.ptp(x) == 0.0:
        raise ValueError(f'samples are constant ({x[0]!r}): no distribution to fit')
    return x


def mle(family: str, x: FloatArray) -> tuple[float, ...]:
    """The maximum-likelihood parameters of ``family`` (all free but weibull_min's loc).

    lognorm keeps a free location (three parameters): the responses sit far from zero (a
    tension around its static value), where loc = 0 cannot fit spread and skew
    independently; scipy maximises its profile likelihood over loc < min(x), which finds
    the local maximum that exists there (Hill 1963). weibull_min has its location fixed at
    0 (two parameters, positive samples only): with a free location its likelihood is
    unbounded as loc nears min(x) when the shape is below 1 (Smith 1985), and scipy's
    general optimiser can end with loc above some samples, where the density is zero.
    genextreme, free, covers the three-parameter Weibull-type tails.
    """
    fixed = {}
    if family in FIXED_LOC:
        fixed['floc'] = FIXED_LOC[family]
        if np.min(x) <= fixed['floc']:
            raise ValueError(f'{family} needs samples above {fixed["floc"]} '
                             f'(its location is fixed there), the minimum is {np.min(x)}')
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        # The optimisers probe parameters where the density under- or overflows; the result
        # is checked for finiteness by the caller instead.
        warnings.simplefilter('ignore', RuntimeWarning)
        return tuple(float(p) for p in getattr(stats, family).fit(x, **fixed))


def ks_statistic(x_sorted: FloatArray, family: str, params: tuple[float, ...]) -> float:
    """The two-sided Kolmogorov-Smirnov distance between sorted samples and a CDF."""
    u = getattr(stats, family).cdf(x_sorted, *params)
    n = x_sorted.size
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - u), np.max(u - (i - 1) / n)))


def fit_candidate(family: str, x: FloatArray, gof_resamples: int,
                  rng: np.random.Generator) -> Candidate:
    """``family`` fitted to ``x`` and scored (see :func:`fit_response`)."""
    params = mle(family, x)
    log_likelihood = float(np.sum(getattr(stats, family).logpdf(x, *params)))
    if not (np.all(np.isfinite(params)) and np.isfinite(log_likelihood)):
        raise ValueError(f'the fit did not converge (parameters {params})')
    x_sorted = np.sort(x)
    d = ks_statistic(x_sorted, family, params)
    if gof_resamples:
        draws = getattr(stats, family).rvs(*params, size=(gof_resamples, x.size),
                                           random_state=rng)
        null = [ks_statistic(np.sort(y), family, mle(family, y)) for y in draws]
        p = float((1 + np.count_nonzero(np.asarray(null) >= d)) / (gof_resamples + 1))
    else:
        p = float(stats.kstwo.sf(d, x.size))
    free = len(params) - (family in FIXED_LOC)
    return Candidate(family, params, log_likelihood, 2.0 * free - 2.0 * log_likelihood, d, p)


def fit_response(samples: npt.ArrayLike, families: Sequence[str] = FAMILIES,
                 gof_level: float = 0.05, gof_resamples: int = 0,
                 seed: int | None = 0) -> FitReport:
    """Each family fitted by maximum likelihood and the best chosen.

    Scores: the Kolmogorov-Smirnov distance D and its p-value, and AIC = 2k - 2 ln L
    (Akaike 1974) with k the number of fitted parameters. With ``gof_resamples = 0`` the
    p-value is that of D for a fully specified distribution (scipy.stats.kstwo); with
    parameters fitted to the same data it is optimistic, too large (Lilliefors 1967), so the
    test rejects too rarely. With ``gof_resamples = B`` it is the parametric bootstrap
    p-value instead: D of B samples drawn from the fit, each refitted (Stute, Gonzalez
    Manteiga & Presedo Quindimil 1993; as scipy.stats.goodness_of_fit), correct but B fits
    per family (a GEV fit of 2000 samples takes ~20 ms).

    Rule: the lowest AIC among the families whose KS p-value is at least ``gof_level``; if
    none is, the lowest AIC of all, with ``adequate`` False. A family whose fit fails is
    listed in ``failures``.
    """
    x = fittable(samples)
    unknown = [f for f in families if f not in FAMILIES]
    if unknown or not families:
        raise ValueError(f'families must be among {FAMILIES}, got {list(families)}')
    rng = np.random.default_rng(seed)
    candidates: list[Candidate] = []
    failures: dict[str, str] = {}
    for family in families:
        try:
            candidates.append(fit_candidate(family, x, gof_resamples, rng))
        except (ValueError, RuntimeError) as error:  # scipy's FitError is a RuntimeError
            failures[family] = str(error)
    if not candidates:
        raise ValueError(f'no family could be fitted: {failures}')
    passing = [c for c in candidates if c.ks_pvalue >= gof_level]
    best = min(passing or candidates, key=lambda c: c.aic)
    return FitReport(x.size, tuple(candidates), failures, best, bool(passing), gof_level,
                     gof_resamples)


def clopper_pearson(count: npt.ArrayLike, n: npt.ArrayLike,
                    confidence: float = 0.95) -> tuple[FloatArray, FloatArray]:
    """The exact binomial interval of ``count`` successes in ``n`` trials (Clopper & Pearson
    1934), from beta quantiles; elementwise."""
    k = np.asarray(count, dtype=float)
    m = np.asarray(n, dtype=float)
    alpha = 1.0 - confidence
    with np.errstate(invalid='ignore'):  # the beta at k = 0 or k = n, replaced below
        low = np.where(k > 0, stats.beta.ppf(alpha / 2, k, m - k + 1), 0.0)
        high = np.where(k < m, stats.beta.ppf(1 - alpha / 2, k + 1, m - k), 1.0)
    return low, high


def check_confidence(confidence: float) -> None:
    """A ValueError unless ``confidence`` is in (0, 1)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must be in (0, 1), got {confidence}')


def passes(x: FloatArray, limit: float, upper: bool) -> npt.NDArray[np.bool_]:
    """Which samples pass the limit: strictly above it (``upper``) or strictly below."""
    return x > limit if upper else x < limit


def tail(family: str, params: tuple[float, ...], limit: float, upper: bool) -> float:
    """The probability of passing the limit under ``family`` with ``params``."""
    distribution = getattr(stats, family)
    return float(distribution.sf(limit, *params) if upper else distribution.cdf(limit, *params))


def exceedance(samples: npt.ArrayLike, limit: float, upper: bool = True,
               fit: FitReport | None = None, confidence: float = 0.95,
               resamples: int = 200, seed: int | None = 0) -> Exceedance:
    """The probability that the response passes ``limit``, counted and from the best fit.

    Counted: k of n samples, with the exact Clopper-Pearson interval. Fitted: the best
    family's tail probability (``fit`` or :func:`fit_response` of the samples), with the
    percentile interval of a parametric bootstrap (Efron & Tibshirani 1993, ch. 6 and 13):
    ``resamples`` samples of size n drawn from the fit, each refitted by the same family
    (the choice of family is held fixed), each giving a tail probability. The percentile
    interval is first-order accurate: for P(X > 1.645) = 0.05 of a normal fitted to 500
    samples it covers 93 % of the time at 95 %.
    """
    check_confidence(confidence)
    if resamples < 1:
        raise ValueError(f'resamples must be at least 1, got {resamples}')
    if fit is None:
        x = fittable(samples)
        fit = fit_response(x)
    else:
        x = as_samples(samples)
        if x.size != fit.n:
            raise ValueError(f'{x.size} samples but the fit was made of {fit.n}')
    count = int(np.count_nonzero(passes(x, limit, upper)))
    low, high = clopper_pearson(count, x.size, confidence)
    best = fit.best
    rng = np.random.default_rng(seed)
    draws = getattr(stats, best.family).rvs(*best.params, size=(resamples, x.size),
                                            random_state=rng)
    boot = [tail(best.family, mle(best.family, y), limit, upper) for y in draws]
    alpha = 1.0 - confidence
    fitted_low, fitted_high = np.quantile(boot, [alpha / 2, 1 - alpha / 2])
    return Exceedance(limit, upper, x.size, count, confidence,
                      Estimate(count / x.size, float(low), float(high)), best.family,
                      Estimate(tail(best.family, best.params, limit, upper), float(fitted_low),
                               float(fitted_high)), resamples)


def convergence(samples: npt.ArrayLike, limit: float, upper: bool = True, steps: int = 20,
                first: int = MIN_SAMPLES, confidence: float = 0.95) -> Convergence:
    """The counted exceedance probability of the first n samples and its Clopper-Pearson
    interval, for n on a geometric grid of about ``steps`` points from ``first`` to all."""
    check_confidence(confidence)
    x = as_samples(samples)
    if steps < 1 or first < 1:
        raise ValueError(f'steps and first must be at least 1, got {steps} and {first}')
    grid = np.unique(np.rint(np.geomspace(min(first, x.size), x.size, steps)).astype(np.int64))
    count = np.cumsum(passes(x, limit, upper), dtype=np.int64)[grid - 1]
    low, high = clopper_pearson(count, grid, confidence)
    return Convergence(limit, upper, confidence, grid, count, count / grid, low, high)


def sensitivity(factors: Mapping[str, npt.ArrayLike], response: npt.ArrayLike) -> Sensitivity:
    """The factors ranked by their standardised rank regression coefficients (SRRC).

    Factors and response are replaced by their ranks, standardised, and the response is
    regressed on all factors at once by least squares (Saltelli et al. 2004, "Sensitivity
    analysis in practice", sec. 1.2.5; Helton & Davis 2003). An SRRC measures a monotone
    effect with the other factors held fixed, so a small effect is not hidden by the scatter
    a large one makes; a non-monotone effect (one rising then falling) shows as weak. Each
    p-value is the regression t-test of its coefficient being zero (n - p - 1 degrees of
    freedom). R^2 near 1 says the ranks are nearly linear in the factors' ranks, so the
    ranking describes the response well; a low R^2 says it does not.
    """
    y = as_samples(response, 'the response')
    if not factors:
        raise ValueError('no factors given')
    columns = []
    for name, values in factors.items():
        column = as_samples(values, f'factor {name!r}')
        if column.size != y.size:
            raise ValueError(f'factor {name!r} has {column.size} values, the response {y.size}')
        if np.ptp(column) == 0.0:
            raise ValueError(f'factor {name!r} is constant')
        columns.append(column)
    n, p = y.size, len(columns)
    if n < p + 2:
        raise ValueError(f'{n} samples are too few for {p} factors (at least {p + 2})')
    if np.ptp(y) == 0.0:
        raise ValueError('the response is constant')
    ranks = np.column_stack([stats.rankdata(c) for c in columns])
    design = (ranks - ranks.mean(axis=0)) / ranks.std(axis=0)
    target = stats.rankdata(y)
    target = (target - target.mean()) / target.std()
    srrc, _, rank, _ = np.linalg.lstsq(design, target, rcond=None)
    if rank < p:
        raise ValueError('the factors are collinear: their effects cannot be separated')
    residual = target - design @ srrc
    dof = n - p - 1
    r_squared = 1.0 - float(residual @ residual) / float(target @ target)
    variance = float(residual @ residual) / dof * np.diag(np.linalg.inv(design.T @ design))
    with np.errstate(divide='ignore'):  # a perfect fit: zero variance, p-values of zero
        t = np.abs(srrc) / np.sqrt(variance)
    p_values = 2.0 * stats.t.sf(t, dof)
    effects = [FactorEffect(name, float(s), float(pv))
               for name, s, pv in zip(factors, srrc, p_values, strict=True)]
    return Sensitivity(tuple(sorted(effects, key=lambda e: -abs(e.srrc))), r_squared)
