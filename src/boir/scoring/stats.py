"""Aggregate statistics of trial scores: Table I, Table II and η² (docs/methods.md §6).

All functions take :class:`boir.scoring.metrics.TrialScore` values as given. For the paper's numbers
(``--paper-rounding``) the caller first rounds every score with
:func:`boir.scoring.metrics.paper_rounded`, because the paper rounded each trial before every
aggregate (Table I, Table II and η² alike).

* :func:`describe` -- Table I: mean and sample SD (``ddof=1``) per scenario and method.
* :func:`paired_comparisons` -- Table II: per pair of methods and metric, a paired t-test when
  Shapiro–Wilk finds both methods' values normal, else a Wilcoxon signed-rank test reported as
  Z; Bonferroni-corrected p-values.
* :func:`eta_squared` -- classic η² of a one-way repeated-measures ANOVA over the paper's
  methods.

Scenarios come out in natural order (``"2"`` before ``"10"``, ``"S2"`` before ``"S10"``;
numbered ones before the rest), methods in the order of :data:`METHOD_ORDER`, then any others
alphabetically (ignoring case).

Examples
--------
>>> from boir.scoring.metrics import TrialScore
>>> scores = [TrialScore("1", t, m, 100, acc, ll)
...           for t, (a, b) in enumerate([(80.0, 60.0), (90.0, 62.0), (85.0, 67.0)], start=1)
...           for m, acc, ll in (("BOIR", a, 0.2), ("RBII-1", b, 1.5))]
>>> [(r.method, r.accuracy_mean, r.accuracy_sd) for r in describe(scores)]
[('BOIR', 85.0, 5.0), ('RBII-1', 63.0, 3.605551275463989)]
>>> [round(e.eta_squared, 4) for e in eta_squared(scores)]
[0.9052, 1.0]
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.filters.methods import PAPER_METHOD_ORDER, PAPER_PAIRS, method_names
from boir.filters.methods import methods as registered_methods
from boir.scoring.metrics import TrialScore
from boir.trial import FloatArray

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "COMPARED_METRICS",
    "METHOD_ORDER",
    "METRICS",
    "PAPER_METHODS",
    "PAPER_PAIRS",
    "TIE_SIGNIFICANT_DIGITS",
    "EffectSize",
    "Table1Row",
    "Table2Row",
    "WilcoxonResult",
    "all_pairs",
    "bootstrap_ci",
    "describe",
    "eta_squared",
    "paired_comparisons",
    "paired_t",
    "shapiro_normal",
    "wilcoxon_z",
]

METHOD_ORDER: tuple[str, ...] = PAPER_METHOD_ORDER
"""Order of the paper's methods in every output (:data:`boir.filters.methods.PAPER_METHOD_ORDER`);
the other registered methods follow in registration order, unregistered names alphabetically."""

PAPER_METHODS: tuple[str, ...] = tuple(m.name for m in registered_methods() if m.in_paper)
"""The methods of the paper's Table I; η² is computed over those present in a scenario."""

METRICS: tuple[str, ...] = ("accuracy", "logloss")
"""The paper's metrics, as :class:`boir.scoring.metrics.TrialScore` attribute names (η² is of
these)."""

COMPARED_METRICS: tuple[str, ...] = ("accuracy", "logloss", "earliness")
"""The metrics of Table II; earliness only where every score of the pair has it."""

#: Higher is better for these metrics; lower for the others.
_HIGHER_IS_BETTER = frozenset({"accuracy"})

BOOTSTRAP_RESAMPLES = 10_000
"""Resamples of the bootstrap confidence intervals of Table I (:func:`bootstrap_ci`)."""

TIE_SIGNIFICANT_DIGITS = 12
"""Significant digits to which paired differences are rounded when comparing them.

Used for ranking (ties) in :func:`wilcoxon_z` and for the "all differences equal" check that
rules out the t-test. Subtracting decimal values leaves float noise
(``0.35 - 0.12 != 0.45 - 0.22``); at 12 significant digits such differences are equal, as they
are on paper. The test statistics themselves are computed from the unrounded values.
"""


@dataclass(frozen=True)
class Table1Row:
    """Descriptive statistics of one method in one scenario (a row of Table I).

    The SDs are sample SDs (``ddof=1``); with a single trial the SD is reported as ``0.0``.
    Earliness (mean settle fraction) and switches are None when the scores lack them; the
    ``*_ci_low``/``*_ci_high`` pairs are 95 % BCa bootstrap intervals of the means
    (:func:`bootstrap_ci`), None when not computed.
    """

    scenario: str
    method: str
    n_trials: int
    accuracy_mean: float
    accuracy_sd: float
    logloss_mean: float
    logloss_sd: float
    earliness_mean: float | None = None
    earliness_sd: float | None = None
    switches_mean: float | None = None
    accuracy_ci_low: float | None = None
    accuracy_ci_high: float | None = None
    logloss_ci_low: float | None = None
    logloss_ci_high: float | None = None
    earliness_ci_low: float | None = None
    earliness_ci_high: float | None = None


@dataclass(frozen=True)
class Table2Row:
    """One paired comparison (a cell pair of Table II).

    Attributes
    ----------
    scenario, method_a, method_b : str
        The comparison is of ``method_a`` minus ``method_b``.
    metric : str
        ``"accuracy"`` or ``"logloss"``.
    test : str
        ``"t"`` (paired t-test; ``statistic`` is t with ``n_pairs - 1`` degrees of freedom) or
        ``"wilcoxon"`` (signed-rank test; ``statistic`` is Z of the normal approximation,
        ``(T - n(n+1)/4) / sd`` with ``T = min(W+, W-)``, so never positive).
    statistic : float
        The test statistic.
    p_corrected : float
        Two-sided p-value times the number of pairs evaluated in the scenario, capped at 1.
    n_pairs : int
        Number of paired trials.
    p_uncorrected : float or None
        The two-sided p-value before the Bonferroni correction (None if not recorded).
    family_size : int
        The Bonferroni factor c: pairs compared in the scenario for this metric.
    better : str
        The method with the better mean (accuracy higher, log-loss and earliness lower);
        ``""`` when the means are equal.
    effect : float
        Cohen's d_z (mean difference / SD of the differences, a − b) for a t-test; the
        matched-pairs rank-biserial correlation ``(W+ − W−) / (W+ + W−)`` for Wilcoxon.
    effect_kind : str
        ``"cohen_dz"`` or ``"rank_biserial"``.
    """

    scenario: str
    method_a: str
    method_b: str
    metric: str
    test: str
    statistic: float
    p_corrected: float
    n_pairs: int = 0
    p_uncorrected: float | None = None
    family_size: int = 0
    better: str = ""
    effect: float = 0.0
    effect_kind: str = ""

    @property
    def p_raw(self) -> float | None:
        """The p-value before the Bonferroni correction (``p_uncorrected``)."""
        return self.p_uncorrected


@dataclass(frozen=True)
class EffectSize:
    """Classic η² of a scenario's paper methods for one metric."""

    scenario: str
    metric: str
    eta_squared: float


@dataclass(frozen=True)
class WilcoxonResult:
    """Result of :func:`wilcoxon_z`."""

    #: ``min(W+, W-)``, the smaller signed-rank sum (zero differences dropped).
    t: float
    #: The normal approximation ``(t - n(n+1)/4) / sd``, ``<= 0``; ``0.0`` if no difference is
    #: non-zero.
    z: float
    #: Two-sided p-value ``2 * (1 - Phi(|z|))``; ``1.0`` if no difference is non-zero.
    p: float
    #: Number of non-zero differences.
    n: int


def _natural_key(text: str) -> tuple[tuple[int, int, str], ...]:
    parts = re.split(r"(\d+)", text)
    chunks = [(0, int(p), "") if p.isdigit() else (1, 0, p) for p in parts if p]
    return (*chunks, (2, 0, text))


def _method_key(method: str) -> tuple[int, str, str]:
    order = method_names()
    if method in order:
        return (order.index(method), "", "")
    return (len(order), method.casefold(), method)


_Grouped = dict[str, dict[str, dict[int, TrialScore]]]


def _group(scores: Iterable[TrialScore]) -> _Grouped:
    """scenario -> method -> trial -> score, in output order; checks duplicates and values."""
    grouped: _Grouped = {}
    for s in scores:
        if not isinstance(s, TrialScore):
            raise DataError(f"expected TrialScore values, got {type(s).__name__}: {s!r}")
        by_trial = grouped.setdefault(s.scenario, {}).setdefault(s.method, {})
        if s.trial in by_trial:
            raise DataError(
                f"two scores for method {s.method!r}, scenario {s.scenario!r}, trial {s.trial}"
            )
        for metric in METRICS:
            value = getattr(s, metric)
            if not math.isfinite(value):
                raise DataError(
                    f"{metric} of method {s.method!r}, scenario {s.scenario!r}, "
                    f"trial {s.trial} is {value}; statistics need finite values"
                )
        by_trial[s.trial] = s
    return {
        scenario: {
            method: dict(sorted(grouped[scenario][method].items()))
            for method in sorted(grouped[scenario], key=_method_key)
        }
        for scenario in sorted(grouped, key=_natural_key)
    }


def _values(by_trial: dict[int, TrialScore], metric: str) -> FloatArray:
    return np.array([getattr(s, metric) for s in by_trial.values()], dtype=np.float64)


def _check_same_trials(scenario: str, by_method: dict[str, dict[int, TrialScore]]) -> None:
    methods = list(by_method)
    reference = set(by_method[methods[0]])
    for method in methods[1:]:
        trials = set(by_method[method])
        if trials != reference:
            only_a = sorted(reference - trials)
            only_b = sorted(trials - reference)
            raise DataError(
                f"scenario {scenario!r}: cannot pair {methods[0]!r} with {method!r} by trial; "
                f"trials only in {methods[0]!r}: {only_a}, only in {method!r}: {only_b}"
            )


def describe(
    scores: Sequence[TrialScore],
    *,
    ci_resamples: int | None = None,
    seed: int = 0,
) -> list[Table1Row]:
    """Table I: mean and sample SD of accuracy and log-loss per scenario and method.

    Also earliness (mean and SD) and switches (mean) where the scores have them, and the 95 %
    BCa bootstrap interval of each mean (:func:`bootstrap_ci`).

    Parameters
    ----------
    scores : sequence of TrialScore
        One score per (scenario, method, trial); rounded by the caller if wanted.
    ci_resamples : int or None
        Bootstrap resamples per interval (:data:`BOOTSTRAP_RESAMPLES` in an evaluation;
        None or 0, the default here: no intervals).
    seed : int
        Seed of every interval's resampling.

    Returns
    -------
    list of Table1Row
        Scenarios in natural order, methods in :data:`METHOD_ORDER` then alphabetically.
        SD uses ``ddof=1``; for a method with a single trial, where the sample SD is undefined,
        it is reported as ``0.0`` (never NaN). An empty input gives an empty list.

    Raises
    ------
    DataError
        On two scores for the same (scenario, method, trial) or a non-finite value.

    Examples
    --------
    >>> from boir.scoring.metrics import TrialScore
    >>> rows = describe([TrialScore("1", 1, "ECF", 50, 80.0, 0.3),
    ...                  TrialScore("1", 2, "ECF", 60, 90.0, 0.1)])
    >>> rows[0].n_trials, rows[0].accuracy_mean, round(rows[0].accuracy_sd, 4)
    (2, 85.0, 7.0711)
    """
    rows: list[Table1Row] = []
    wanted: list[tuple[int, str, FloatArray]] = []
    for scenario, by_method in _group(scores).items():
        for method, by_trial in by_method.items():
            stats: list[float] = []
            for metric in METRICS:
                x = _values(by_trial, metric)
                stats += [float(np.mean(x)), float(np.std(x, ddof=1)) if x.size > 1 else 0.0]
            extra: dict[str, Any] = {}
            early = _optional_values(by_trial, "earliness")
            if early is not None:
                extra["earliness_mean"] = float(np.mean(early))
                extra["earliness_sd"] = float(np.std(early, ddof=1)) if early.size > 1 else 0.0
            switched = _optional_values(by_trial, "switches")
            if switched is not None:
                extra["switches_mean"] = float(np.mean(switched))
            if ci_resamples:
                for metric in COMPARED_METRICS:
                    values = _optional_values(by_trial, metric)
                    if values is not None:
                        wanted.append((len(rows), metric, values))
            row = Table1Row(scenario, method, len(by_trial), *stats)
            rows.append(dataclasses.replace(row, **extra))
    # The intervals: one bootstrap per number of trials, over every row and metric at once.
    for n in sorted({v.size for _, _, v in wanted}):
        group = [(i, metric, v) for i, metric, v in wanted if v.size == n]
        matrix = np.stack([v for _, _, v in group])
        intervals = _bootstrap_rows(matrix, 0.95, int(ci_resamples or 0), seed)
        for (i, metric, _), (low, high) in zip(group, intervals, strict=True):
            bounds: dict[str, Any] = {f"{metric}_ci_low": low, f"{metric}_ci_high": high}
            rows[i] = dataclasses.replace(rows[i], **bounds)
    return rows


def _optional_values(by_trial: dict[int, TrialScore], metric: str) -> FloatArray | None:
    """The values of ``metric`` (earliness, switches may be None), or None if any is missing."""
    values = [getattr(s, metric) for s in by_trial.values()]
    if not values or any(v is None for v in values):
        return None
    return np.asarray(values, dtype=np.float64)


def bootstrap_ci(
    values: npt.ArrayLike,
    *,
    confidence: float = 0.95,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = 0,
) -> tuple[float, float]:
    """A BCa bootstrap confidence interval of the mean (:func:`scipy.stats.bootstrap`).

    Seeded (``numpy.random.default_rng(seed)``), so the same values give the same interval.
    Fewer than two values, or values all equal, give ``(mean, mean)``: nothing varies. Where
    BCa is undefined (its acceleration needs varying jackknife means) the percentile interval
    is used.

    Examples
    --------
    >>> low, high = bootstrap_ci([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], n_resamples=2000)
    >>> bool(2.0 < low < 4.5 < high < 7.0)
    True
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise DataError("bootstrap_ci: expected a non-empty 1-d array of finite values")
    (interval,) = _bootstrap_rows(x[np.newaxis, :], confidence, n_resamples, seed)
    return interval


#: At most this many resampled values are held at once (rows x resamples x trials).
_BOOTSTRAP_CHUNK = 4_000_000


def _bootstrap_rows(
    x: FloatArray, confidence: float, n_resamples: int, seed: int
) -> list[tuple[float, float]]:
    """BCa intervals of the mean of each row of ``x`` (one seeded scipy call for all rows).

    scipy draws one set of resample indices for every row, so a row's interval does not
    depend on the other rows or the batch size.
    """
    if isinstance(n_resamples, bool) or not isinstance(n_resamples, int) or n_resamples < 1:
        raise ParameterError(f"n_resamples: expected a positive integer, got {n_resamples!r}")
    if not 0.0 < confidence < 1.0:
        raise ParameterError(f"confidence: expected a number in (0, 1), got {confidence!r}")
    means = np.mean(x, axis=1)
    out = [(float(m), float(m)) for m in means]
    varies = [
        i for i in range(x.shape[0]) if x.shape[1] >= 2 and float(np.ptp(_denoise(x[i]))) > 0.0
    ]
    if not varies:
        return out
    import warnings

    from scipy import stats as sps

    todo = varies
    for method in ("BCa", "percentile"):
        if not todo:
            break
        data = x[todo]
        batch = max(1, min(n_resamples, _BOOTSTRAP_CHUNK // (data.shape[0] * data.shape[1])))
        with warnings.catch_warnings():
            # scipy warns where BCa's acceleration is undefined; the percentile interval follows
            warnings.simplefilter("ignore")
            res = sps.bootstrap(
                (data,),
                np.mean,
                confidence_level=confidence,
                n_resamples=n_resamples,
                method=method,
                rng=np.random.default_rng(seed),
                vectorized=True,
                axis=-1,
                batch=batch,
            )
        lows = np.atleast_1d(res.confidence_interval.low)
        highs = np.atleast_1d(res.confidence_interval.high)
        left = []
        for k, i in enumerate(todo):
            low, high = float(lows[k]), float(highs[k])
            if math.isfinite(low) and math.isfinite(high):
                out[i] = (low, high)
            else:
                left.append(i)
        todo = left
    return out


def shapiro_normal(values: FloatArray, alpha: float = 0.05) -> bool:
    """Whether Shapiro–Wilk does not reject normality (``p > alpha``).

    The test is undefined for fewer than 3 values or for values that are all equal; such
    samples are treated as **not** normal, so the caller falls back to a rank test.

    Examples
    --------
    >>> import numpy as np
    >>> shapiro_normal(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    True
    >>> shapiro_normal(np.array([7.0, 7.0, 7.0, 7.0]))
    False
    """
    x = np.asarray(values, dtype=np.float64)
    if x.size < 3 or float(np.ptp(x)) == 0.0:
        return False
    from scipy import stats as sps  # scipy.stats takes most of a second to import

    return bool(float(sps.shapiro(x).pvalue) > alpha)


def _paired(a: FloatArray, b: FloatArray, test: str) -> tuple[FloatArray, FloatArray]:
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise DataError(
            f"{test}: a and b must be 1-d arrays of the same length, got shapes "
            f"{x.shape} and {y.shape}"
        )
    return x, y


def _denoise(values: FloatArray) -> FloatArray:
    """Values rounded to :data:`TIE_SIGNIFICANT_DIGITS` significant digits."""
    return np.array([float(f"{v:.{TIE_SIGNIFICANT_DIGITS}g}") for v in values], dtype=np.float64)


def _all_equal(values: FloatArray) -> bool:
    return values.size == 0 or float(np.ptp(_denoise(values))) == 0.0


def paired_t(a: FloatArray, b: FloatArray) -> tuple[float, float]:
    """Paired t-test of ``a - b``: ``(t, two-sided p)``, via :func:`scipy.stats.ttest_rel`.

    Requires at least 2 pairs whose differences are not all equal, after rounding to
    :data:`TIE_SIGNIFICANT_DIGITS` significant digits (otherwise t is undefined or infinite;
    :func:`paired_comparisons` uses the Wilcoxon test then).

    Examples
    --------
    >>> import numpy as np
    >>> t, p = paired_t(np.array([3.0, 5.0, 7.0]), np.array([1.0, 2.0, 3.0]))
    >>> round(t, 4), round(p, 4)  # d = 2, 3, 4: mean 3, SD 1, t = 3 / (1 / sqrt 3)
    (5.1962, 0.0351)
    """
    x, y = _paired(a, b, "paired t-test")
    if x.size < 2 or _all_equal(x - y):
        raise DataError("paired t-test: needs at least 2 pairs whose differences are not all equal")
    from scipy import stats as sps

    res = sps.ttest_rel(x, y)
    return float(res.statistic), float(res.pvalue)


def wilcoxon_z(a: FloatArray, b: FloatArray) -> WilcoxonResult:
    """Wilcoxon signed-rank test of ``a - b`` by the normal approximation, as Z.

    Zero differences are dropped; the absolute differences (rounded to
    :data:`TIE_SIGNIFICANT_DIGITS` significant digits) get average ranks. With ``n`` non-zero
    differences, ``T = min(W+, W-)`` and

    ``Z = (T - n(n+1)/4) / sqrt(n(n+1)(2n+1)/24 - sum(t^3 - t)/48)``

    summing over groups of ``t`` tied ranks; no continuity correction. This is the Z of
    ``scipy.stats.wilcoxon(a, b, method="approx")`` (its ``zstatistic``). If every difference
    is zero the result is ``Z = 0.0, p = 1.0, n = 0``.

    Examples
    --------
    >>> import numpy as np
    >>> r = wilcoxon_z(np.arange(20.0) + 10.0, np.zeros(20))  # all 20 differences positive
    >>> r.t, round(r.z, 2), r.n  # (0 - 105) / sqrt(717.5)
    (0.0, -3.92, 20)
    """
    from scipy import stats as sps

    x, y = _paired(a, b, "wilcoxon")
    d = x - y
    d = d[d != 0.0]
    n = int(d.size)
    if n == 0:
        return WilcoxonResult(t=0.0, z=0.0, p=1.0, n=0)
    magnitude = _denoise(np.abs(d))
    ranks = np.asarray(sps.rankdata(magnitude), dtype=np.float64)
    w_plus = float(np.sum(ranks[d > 0]))
    w_minus = float(np.sum(ranks[d < 0]))
    t = min(w_plus, w_minus)
    _, counts = np.unique(magnitude, return_counts=True)
    tie_term = float(np.sum(counts.astype(np.float64) ** 3 - counts)) / 48.0
    variance = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term  # > 0 for every n >= 1
    z = (t - n * (n + 1) / 4.0) / math.sqrt(variance)
    p = min(1.0, float(2.0 * sps.norm.sf(abs(z))))
    return WilcoxonResult(t=t, z=z, p=p, n=n)


def all_pairs(methods: Sequence[str]) -> list[tuple[str, str]]:
    """Every pair of ``methods``, each once, in the given order: ``(m_i, m_j)`` for i < j.

    Examples
    --------
    >>> all_pairs(["BOIR", "RBII-1", "ECF"])
    [('BOIR', 'RBII-1'), ('BOIR', 'ECF'), ('RBII-1', 'ECF')]
    """
    names = list(dict.fromkeys(methods))
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]


def _rank_biserial(a: FloatArray, b: FloatArray) -> float:
    """Matched-pairs rank-biserial correlation ``(W+ - W-) / (W+ + W-)`` of ``a - b``."""
    from scipy import stats as sps

    d = a - b
    d = d[d != 0.0]
    if d.size == 0:
        return 0.0
    ranks = np.asarray(sps.rankdata(_denoise(np.abs(d))), dtype=np.float64)
    w_plus = float(np.sum(ranks[d > 0]))
    w_minus = float(np.sum(ranks[d < 0]))
    return (w_plus - w_minus) / (w_plus + w_minus)


def _cohen_dz(a: FloatArray, b: FloatArray) -> float:
    """Cohen's d_z: mean of ``a - b`` over the sample SD of ``a - b``."""
    d = a - b
    sd = float(np.std(d, ddof=1)) if d.size > 1 else 0.0
    return float(np.mean(d)) / sd if sd > 0.0 else 0.0


def _better(method_a: str, method_b: str, a: FloatArray, b: FloatArray, metric: str) -> str:
    mean_a, mean_b = float(np.mean(a)), float(np.mean(b))
    if float(f"{mean_a - mean_b:.{TIE_SIGNIFICANT_DIGITS}g}") == 0.0:
        return ""
    a_wins = mean_a > mean_b if metric in _HIGHER_IS_BETTER else mean_a < mean_b
    return method_a if a_wins else method_b


def paired_comparisons(
    scores: Sequence[TrialScore],
    alpha: float = 0.05,
    *,
    comparisons: Mapping[str, int] | None = None,
    pairs: Sequence[tuple[str, str]] | None = None,
) -> list[Table2Row]:
    """Table II: paired comparisons of method pairs, Bonferroni-corrected.

    In each scenario the pairs (``pairs``, by default :data:`PAPER_PAIRS`) whose two methods
    are both present are evaluated, in that order, each for accuracy, log-loss and, where
    every score of both methods has it, earliness. The two methods' scores are
    paired by trial number. If Shapiro–Wilk (:func:`shapiro_normal`, at ``alpha``) finds each
    method's values normal, a paired t-test of a − b is used (:func:`paired_t`); otherwise,
    and also when the differences are all equal (t undefined or infinite; compared at
    :data:`TIE_SIGNIFICANT_DIGITS` significant digits), the Wilcoxon
    signed-rank test (:func:`wilcoxon_z`). All-zero differences give ``Z = 0.0``, ``p = 1.0``.
    Bonferroni: ``p_corrected = min(1, p * c)``, with c from ``comparisons`` for the scenario
    (the size of the family of comparisons; :func:`boir.scoring.evaluation.evaluate` passes the
    paper's: 3, or 6 where BOIR-AIRM applies, for the paper's pairs) or, by default, the
    number of pairs compared in the scenario for the metric. Each row also says which method
    has the better mean and an effect size (Cohen's d_z for t, rank-biserial for Wilcoxon).

    Parameters
    ----------
    scores : sequence of TrialScore
        Rounded by the caller if wanted (:func:`boir.scoring.metrics.paper_rounded`).
    alpha : float
        Significance level of the Shapiro–Wilk normality checks, in (0, 1).
    comparisons : mapping, optional
        ``scenario -> c``, the Bonferroni factor; at least the number of pairs evaluated.
    pairs : sequence of (str, str), optional
        The pairs to compare (a − b); default :data:`PAPER_PAIRS`.

    Returns
    -------
    list of Table2Row
        Scenarios in natural order; an empty list if no pair is present.

    Raises
    ------
    ParameterError
        If ``alpha`` is not in (0, 1).
    DataError
        If the two methods of a pair were scored on different trials, on duplicate scores, or
        on non-finite values.

    Examples
    --------
    >>> from boir.scoring.metrics import TrialScore
    >>> scores = [TrialScore("1", t, m, 100, acc, 0.5)
    ...           for t in range(1, 21)
    ...           for m, acc in (("BOIR", 60.0 + t), ("ECF", 50.0))]
    >>> row = paired_comparisons(scores)[0]
    >>> row.method_a, row.method_b, row.metric, row.test, round(row.statistic, 2)
    ('BOIR', 'ECF', 'accuracy', 'wilcoxon', -3.92)
    >>> row.better, row.effect, row.effect_kind, row.family_size
    ('BOIR', 1.0, 'rank_biserial', 1)
    """
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not 0.0 < alpha < 1.0:
        raise ParameterError(f"alpha: expected a number in (0, 1), got {alpha!r}")
    wanted = PAPER_PAIRS if pairs is None else tuple(pairs)
    rows: list[Table2Row] = []
    for scenario, by_method in _group(scores).items():
        present = [(a, b) for a, b in wanted if a in by_method and b in by_method and a != b]
        present = list(dict.fromkeys(present))
        family = len(present) if comparisons is None else comparisons.get(scenario, len(present))
        if isinstance(family, bool) or not isinstance(family, int) or family < len(present):
            raise ParameterError(
                f"comparisons[{scenario!r}]: expected an integer >= {len(present)} (the pairs "
                f"evaluated), got {family!r}"
            )
        # Earliness rows come only for pairs whose scores all have it; its family is theirs.
        with_metric = {
            metric: [
                pair
                for pair in present
                if metric in METRICS
                or all(_optional_values(by_method[m], metric) is not None for m in pair)
            ]
            for metric in COMPARED_METRICS
        }
        for method_a, method_b in present:
            _check_same_trials(scenario, {m: by_method[m] for m in (method_a, method_b)})
            for metric in COMPARED_METRICS:
                if (method_a, method_b) not in with_metric[metric]:
                    continue
                c = family if metric in METRICS else len(with_metric[metric])
                if comparisons is not None and metric not in METRICS:
                    c = max(c, family)
                a = _values(by_method[method_a], metric)
                b = _values(by_method[method_b], metric)
                if shapiro_normal(a, alpha) and shapiro_normal(b, alpha) and not _all_equal(a - b):
                    test = "t"
                    statistic, p = paired_t(a, b)
                    effect, kind = _cohen_dz(a, b), "cohen_dz"
                else:
                    test = "wilcoxon"
                    w = wilcoxon_z(a, b)
                    statistic, p = w.z, w.p
                    effect, kind = _rank_biserial(a, b), "rank_biserial"
                rows.append(
                    Table2Row(
                        scenario=scenario,
                        method_a=method_a,
                        method_b=method_b,
                        metric=metric,
                        test=test,
                        statistic=statistic,
                        p_corrected=min(1.0, p * c),
                        n_pairs=int(a.size),
                        p_uncorrected=p,
                        family_size=c,
                        better=_better(method_a, method_b, a, b, metric),
                        effect=effect,
                        effect_kind=kind,
                    )
                )
    return rows


def eta_squared(scores: Sequence[TrialScore]) -> list[EffectSize]:
    """Classic η² of a one-way repeated-measures ANOVA over each scenario's paper methods.

    For the k methods of :data:`PAPER_METHODS` present in a scenario (ECF-geometric and other
    methods are ignored), each scored on the same n trials, with ``x_ij`` the value of trial i
    under method j:

    ``η² = SS_methods / SS_total``, ``SS_methods = n * sum_j (mean_j - grand_mean)^2``,
    ``SS_total = sum_ij (x_ij - grand_mean)^2``.

    Parameters
    ----------
    scores : sequence of TrialScore
        Rounded by the caller if wanted (:func:`boir.scoring.metrics.paper_rounded`).

    Returns
    -------
    list of EffectSize
        Per scenario (natural order) accuracy then log-loss, in ``[0, 1]``. Scenarios with
        fewer than 2 paper methods are left out (there is no effect to measure). If all values
        of a metric are equal (``SS_total = 0``) η² is reported as ``0.0``.

    Raises
    ------
    DataError
        If the paper methods of a scenario were scored on different trials, on duplicate
        scores, or on non-finite values.

    Examples
    --------
    >>> from boir.scoring.metrics import TrialScore
    >>> scores = [TrialScore("1", 1, "BOIR", 9, 90.0, 0.2),
    ...           TrialScore("1", 2, "BOIR", 9, 80.0, 0.2),
    ...           TrialScore("1", 1, "ECF", 9, 70.0, 0.4), TrialScore("1", 2, "ECF", 9, 60.0, 0.4)]
    >>> [(e.metric, e.eta_squared) for e in eta_squared(scores)]  # SS_methods 400 / SS_total 500
    [('accuracy', 0.8), ('logloss', 1.0)]
    """
    out: list[EffectSize] = []
    for scenario, by_method in _group(scores).items():
        paper = {m: by_method[m] for m in PAPER_METHODS if m in by_method}
        if len(paper) < 2:
            continue
        _check_same_trials(scenario, paper)
        for metric in METRICS:
            x = np.stack([_values(by_trial, metric) for by_trial in paper.values()], axis=1)
            n_trials = x.shape[0]
            grand = float(np.mean(x))
            ss_total = float(np.sum((x - grand) ** 2))
            ss_methods = n_trials * float(np.sum((np.mean(x, axis=0) - grand) ** 2))
            value = 0.0 if ss_total == 0.0 else min(1.0, max(0.0, ss_methods / ss_total))
            out.append(EffectSize(scenario, metric, value))
    return out
