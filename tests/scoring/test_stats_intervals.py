"""Table I's bootstrap intervals against a direct BCa computation, and Table II's winner and
effect size."""

from __future__ import annotations

import numpy as np
import pytest

from boir.scoring.metrics import TrialScore
from boir.scoring.stats import bootstrap_ci, describe, paired_comparisons


def _direct_bca(x: np.ndarray, n: int, seed: int, confidence: float = 0.95) -> tuple[float, float]:
    """BCa interval of the mean, written out from Efron & Tibshirani (1993), ch. 14."""
    from scipy.stats import norm

    rng = np.random.default_rng(seed)
    theta = float(np.mean(x))
    boot = x[rng.integers(0, x.size, size=(n, x.size))].mean(axis=1)
    z0 = norm.ppf(np.mean(boot < theta))
    jack = np.array([np.mean(np.delete(x, i)) for i in range(x.size)])
    d = jack.mean() - jack
    a = np.sum(d**3) / (6.0 * np.sum(d**2) ** 1.5)
    out = []
    for tail in ((1 - confidence) / 2, (1 + confidence) / 2):
        z = norm.ppf(tail)
        q = norm.cdf(z0 + (z0 + z) / (1 - a * (z0 + z)))
        out.append(float(np.quantile(boot, q)))
    return out[0], out[1]


def test_bootstrap_interval_matches_a_direct_bca_computation() -> None:
    x = np.random.default_rng(7).gamma(2.0, 0.2, size=40)  # skewed, as log-loss is
    low, high = bootstrap_ci(x, n_resamples=20_000, seed=1)
    d_low, d_high = _direct_bca(x, 40_000, seed=2)
    width = d_high - d_low
    assert abs(low - d_low) < 0.03 * width
    assert abs(high - d_high) < 0.03 * width
    assert low < float(np.mean(x)) < high
    # Seeded: the same seed gives the same interval.
    assert bootstrap_ci(x, n_resamples=2000, seed=3) == bootstrap_ci(x, n_resamples=2000, seed=3)
    assert bootstrap_ci([2.0, 2.0, 2.0]) == (2.0, 2.0)
    assert bootstrap_ci([4.0]) == (4.0, 4.0)


def test_every_table1_interval_contains_its_mean() -> None:
    rng = np.random.default_rng(0)
    scores = [
        TrialScore(
            s,
            t,
            m,
            10,
            float(rng.uniform(40, 90)),
            float(rng.gamma(2, 0.2)),
            float(rng.uniform(0, 1)),
            int(rng.integers(0, 4)),
        )
        for s in ("1", "2")
        for t in range(1, 13)
        for m in ("BOIR", "ECF")
    ]
    rows = describe(scores, ci_resamples=2000)
    for r in rows:
        for metric in ("accuracy", "logloss", "earliness"):
            low = getattr(r, f"{metric}_ci_low")
            high = getattr(r, f"{metric}_ci_high")
            assert low <= getattr(r, f"{metric}_mean") <= high
        assert r.switches_mean is not None


def test_table2_says_who_won_with_an_effect_size() -> None:
    # Log-loss a - b = -0.1, -0.2, -0.3, -0.4, -0.5 plus noise: normal, so a t-test; d_z by hand.
    diffs = np.array([-0.1, -0.25, -0.3, -0.42, -0.5])
    scores = []
    for t, d in enumerate(diffs, start=1):
        scores.append(TrialScore("1", t, "BOIR", 9, 50.0 + t, 0.6 + 0.01 * t + d, 0.2, 1))
        scores.append(TrialScore("1", t, "ECF", 9, 50.0, 0.6 + 0.01 * t, 0.2 + 0.1 * t, 2))
    rows = {r.metric: r for r in paired_comparisons(scores, pairs=[("BOIR", "ECF")])}
    ll = rows["logloss"]
    assert ll.better == "BOIR"
    assert ll.family_size == 1
    if ll.test == "t":
        assert ll.effect_kind == "cohen_dz"
        assert ll.effect == pytest.approx(diffs.mean() / diffs.std(ddof=1))
    acc = rows["accuracy"]  # a - b = 1..5 > 0: higher accuracy is better
    assert acc.better == "BOIR"
    early = rows["earliness"]  # BOIR 0.2 vs ECF 0.3 .. 0.7: lower is better
    assert early.better == "BOIR"
    if early.test == "wilcoxon":
        assert early.effect_kind == "rank_biserial"
        assert early.effect == -1.0  # every difference negative
    assert ll.p_raw == ll.p_uncorrected
