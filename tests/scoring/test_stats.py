"""Tests of boir.scoring.stats: Table I, Table II and η², against values computed by hand."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
import scipy.stats as sps
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from boir.errors import DataError, ParameterError
from boir.scoring.metrics import TrialScore, paper_rounded
from boir.scoring.stats import (
    METHOD_ORDER,
    PAPER_METHODS,
    PAPER_PAIRS,
    EffectSize,
    Table1Row,
    describe,
    eta_squared,
    paired_comparisons,
    paired_t,
    shapiro_normal,
    wilcoxon_z,
)

pytestmark = pytest.mark.filterwarnings("error")  # degenerate cases must not warn either


def scores_for(
    scenario: str,
    accuracy: dict[str, Sequence[float]],
    logloss: dict[str, Sequence[float]] | None = None,
    trials: Sequence[int] | None = None,
) -> list[TrialScore]:
    """Scores of each method over trials 1..n (or ``trials``); log-loss 0.5 unless given."""
    out = []
    for method, values in accuracy.items():
        losses = [0.5] * len(values) if logloss is None else logloss[method]
        numbers = range(1, len(values) + 1) if trials is None else trials
        for trial, acc, ll in zip(numbers, values, losses, strict=True):
            out.append(TrialScore(scenario, trial, method, 100, float(acc), float(ll)))
    return out


def test_constants() -> None:
    assert PAPER_PAIRS[:3] == (("BOIR", "RBII-1"), ("BOIR", "ECF"), ("ECF", "RBII-1"))
    assert PAPER_PAIRS[3:] == (("BOIR-AIRM", "BOIR"), ("BOIR-AIRM", "RBII-1"), ("BOIR-AIRM", "ECF"))
    assert PAPER_METHODS == ("BOIR", "BOIR-AIRM", "RBII-1", "ECF")
    assert METHOD_ORDER == ("BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric")


# --- Table I --------------------------------------------------------------------------------


def test_describe_by_hand() -> None:
    scores = scores_for(
        "1",
        {"BOIR": [80, 90, 85], "RBII-1": [60, 62, 67]},
        {"BOIR": [0.2, 0.3, 0.1], "RBII-1": [1.5, 1.7, 1.6]},
    )
    boir_row, rbii_row = describe(scores)
    # BOIR accuracy: mean 85; deviations -5, 5, 0 -> SS 50, / (3 - 1) = 25, SD 5
    # BOIR log-loss: mean 0.2; deviations -0.1, 0.1, 0 -> SS 0.02, / 2 = 0.01, SD 0.1
    assert boir_row.logloss_mean == pytest.approx(0.2)
    assert boir_row.logloss_sd == pytest.approx(0.1)
    assert (boir_row.scenario, boir_row.method, boir_row.n_trials) == ("1", "BOIR", 3)
    assert (boir_row.accuracy_mean, boir_row.accuracy_sd) == (85.0, 5.0)
    # RBII-1 accuracy: mean 63; deviations -3, -1, 4 -> SS 26, / 2 = 13, SD sqrt(13) = 3.60555
    assert rbii_row.accuracy_mean == 63.0
    assert rbii_row.accuracy_sd == pytest.approx(math.sqrt(13.0))
    assert rbii_row.logloss_mean == pytest.approx(1.6)
    assert rbii_row.logloss_sd == pytest.approx(0.1)


def test_describe_single_trial_sd_is_zero_not_nan() -> None:
    (row,) = describe(scores_for("2", {"ECF": [54.0]}, {"ECF": [0.46]}))
    assert row == Table1Row("2", "ECF", 1, 54.0, 0.0, 0.46, 0.0)


def test_describe_empty() -> None:
    assert describe([]) == []


def test_describe_orders_scenarios_naturally_and_methods_by_paper_order() -> None:
    methods = ["zeta", "ECF", "BOIR-AIRM", "Alpha", "ECF-geometric", "BOIR", "RBII-1", "beta"]
    scores = [
        TrialScore(scenario, 1, method, 10, 50.0, 0.5)
        for scenario in ["10", "abc", "2", "S10", "1", "S2"]
        for method in methods
    ]
    rows = describe(scores)
    scenarios = list(dict.fromkeys(r.scenario for r in rows))
    assert scenarios == ["1", "2", "10", "S2", "S10", "abc"]
    assert [r.method for r in rows if r.scenario == "1"] == [
        "BOIR",
        "BOIR-AIRM",
        "RBII-1",
        "ECF",
        "ECF-geometric",
        "Alpha",
        "beta",
        "zeta",
    ]


def test_describe_rejects_duplicates_and_non_finite_values() -> None:
    twice = scores_for("1", {"BOIR": [80, 90]}, trials=[3, 3])
    with pytest.raises(DataError, match="two scores for method 'BOIR', scenario '1', trial 3"):
        describe(twice)
    with pytest.raises(DataError, match=r"logloss of method 'RBII-1'.*inf"):
        describe([TrialScore("1", 1, "RBII-1", 5, 20.0, math.inf)])
    with pytest.raises(DataError, match="TrialScore"):
        describe([("1", 1, "BOIR", 5, 20.0, 0.3)])  # type: ignore[list-item]


def test_describe_on_paper_rounded_scores() -> None:
    raw = scores_for("1", {"BOIR": [84.5, 85.49]}, {"BOIR": [0.125, 0.2249]})
    (row,) = describe([paper_rounded(s) for s in raw])
    # rounded per trial first: 85, 85 and 0.13, 0.22
    assert row.accuracy_mean == 85.0
    assert row.accuracy_sd == 0.0
    assert row.logloss_mean == pytest.approx(0.175)


# --- building blocks of Table II ------------------------------------------------------------


def test_paired_t_by_hand() -> None:
    a = np.array([10.0, 12.0, 15.0, 11.0, 14.0])
    b = np.array([8.0, 9.0, 11.0, 10.0, 10.0])
    # d = 2, 3, 4, 1, 4: mean 2.8; SS = .64 + .04 + 1.44 + 3.24 + 1.44 = 6.8; SD = sqrt(6.8 / 4)
    # t = 2.8 / (sqrt(1.7) / sqrt(5)) = 4.8019604, df 4
    t, p = paired_t(a, b)
    assert t == pytest.approx(2.8 / (math.sqrt(1.7) / math.sqrt(5.0)))
    assert t == pytest.approx(4.8019604, abs=1e-7)
    assert p == pytest.approx(2.0 * sps.t.sf(t, 4))
    t_ba, p_ba = paired_t(b, a)
    assert t_ba == pytest.approx(-t)
    assert p_ba == pytest.approx(p)


def test_paired_t_refuses_degenerate_differences() -> None:
    with pytest.raises(DataError, match="not all equal"):
        paired_t(np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 2.0]))
    with pytest.raises(DataError):
        paired_t(np.array([1.0]), np.array([0.0]))


def test_wilcoxon_by_hand_without_ties() -> None:
    d = np.array([1.0, -2.0, 3.0, 4.0, -5.0, 6.0])
    r = wilcoxon_z(d, np.zeros(6))
    # ranks 1..6; W+ = 1 + 3 + 4 + 6 = 14, W- = 2 + 5 = 7, T = 7
    # n = 6: mean 6*7/4 = 10.5, variance 6*7*13/24 = 22.75; Z = (7 - 10.5) / sqrt(22.75)
    assert r.t == 7.0
    assert r.n == 6
    assert r.z == pytest.approx(-3.5 / math.sqrt(22.75))
    assert r.z == pytest.approx(-0.7337994, abs=1e-7)
    assert r.p == pytest.approx(2.0 * sps.norm.cdf(r.z))


def test_wilcoxon_by_hand_with_ties_and_zeros() -> None:
    d = np.array([0.0, 1.0, 1.0, -2.0, 3.0, 3.0, 3.0, 4.0])
    r = wilcoxon_z(d, np.zeros(d.size))
    # the zero is dropped: n = 7; |d| = 1, 1, 2, 3, 3, 3, 4 -> ranks 1.5, 1.5, 3, 5, 5, 5, 7
    # W- = 3 (the -2), W+ = 25, T = 3; mean 7*8/4 = 14
    # variance 7*8*15/24 - ((2^3 - 2) + (3^3 - 3)) / 48 = 35 - 30/48 = 34.375
    assert (r.t, r.n) == (3.0, 7)
    assert r.z == pytest.approx((3.0 - 14.0) / math.sqrt(34.375))
    assert r.z == pytest.approx(-1.8761663, abs=1e-7)


def test_wilcoxon_paper_value_minus_3_92_for_20_same_sign_differences() -> None:
    a = np.arange(20.0) + 1.0  # all 20 differences positive and distinct
    r = wilcoxon_z(a, np.zeros(20))
    # T = 0; mean 20*21/4 = 105; variance 20*21*41/24 = 717.5; Z = -105 / sqrt(717.5)
    assert r.t == 0.0
    assert r.z == pytest.approx(-105.0 / math.sqrt(717.5))
    assert round(r.z, 2) == -3.92
    # the sign does not depend on the direction: T = min(W+, W-)
    assert wilcoxon_z(np.zeros(20), a).z == pytest.approx(r.z)


def test_wilcoxon_paper_value_minus_3_93_comes_from_ties() -> None:
    d = np.array([1.0] * 5 + list(range(2, 17)))  # 20 positive differences, 5 tied
    r = wilcoxon_z(d, np.zeros(20))
    # variance 717.5 - (5^3 - 5) / 48 = 715; Z = -105 / sqrt(715) = -3.9268
    assert r.z == pytest.approx(-105.0 / math.sqrt(715.0))
    assert round(r.z, 2) == -3.93


def test_wilcoxon_matches_scipy_approx() -> None:
    rng = np.random.default_rng(3)
    a = rng.integers(0, 10, 25).astype(float)
    b = rng.integers(0, 10, 25).astype(float)
    ours = wilcoxon_z(a, b)
    theirs = sps.wilcoxon(a, b, method="approx")
    assert ours.t == pytest.approx(float(theirs.statistic))
    assert ours.z == pytest.approx(float(theirs.zstatistic))
    assert ours.p == pytest.approx(float(theirs.pvalue))


@given(
    hnp.arrays(np.int64, st.integers(1, 30), elements=st.integers(-6, 6)).filter(
        lambda d: bool(np.any(d != 0))
    )
)
def test_wilcoxon_matches_scipy_on_random_tied_data(d: np.ndarray) -> None:
    ours = wilcoxon_z(d.astype(float), np.zeros(d.size))
    theirs = sps.wilcoxon(d.astype(float), method="approx")
    assert ours.z == pytest.approx(float(theirs.zstatistic), abs=1e-9)
    assert ours.p == pytest.approx(float(theirs.pvalue), abs=1e-12)
    assert ours.z <= 0.0
    assert 0.0 <= ours.p <= 1.0


def test_wilcoxon_ties_survive_float_noise_of_subtraction() -> None:
    a = np.array([0.35, 0.45, 0.6])
    b = np.array([0.12, 0.22, 0.5])
    assert a[0] - b[0] != a[1] - b[1]  # float noise: 0.22999999999999998 vs 0.23000000000000004
    # as on paper: d = 0.23, 0.23, 0.10 -> same ranks as 23, 23, 10
    assert wilcoxon_z(a, b) == wilcoxon_z(np.array([23.0, 23.0, 10.0]), np.zeros(3))


def test_wilcoxon_all_zero_differences() -> None:
    r = wilcoxon_z(np.array([3.0, 4.0, 5.0]), np.array([3.0, 4.0, 5.0]))
    assert (r.t, r.z, r.p, r.n) == (0.0, 0.0, 1.0, 0)


def test_shapiro_normal() -> None:
    assert shapiro_normal(np.array([10.0, 12.0, 15.0, 11.0, 14.0]))  # p = 0.754
    skewed = np.array([0.0] * 15 + [100.0] * 2 + [1.0, 2.0, 3.0])
    assert not shapiro_normal(skewed)
    assert not shapiro_normal(np.array([5.0, 5.0, 5.0, 5.0]))  # constant: undefined
    assert not shapiro_normal(np.array([1.0, 2.0]))  # n < 3: undefined
    assert not shapiro_normal(np.array([]))


# --- Table II -------------------------------------------------------------------------------


def s1_scores(n: int = 5) -> list[TrialScore]:
    rng = np.random.default_rng(11)
    return scores_for(
        "1",
        {m: list(rng.normal(60.0, 5.0, n)) for m in ("ECF", "RBII-1", "BOIR", "ECF-geometric")},
        {m: list(rng.normal(1.0, 0.1, n)) for m in ("ECF", "RBII-1", "BOIR", "ECF-geometric")},
    )


def test_pairs_without_boir_airm() -> None:
    rows = paired_comparisons(s1_scores())
    assert [(r.method_a, r.method_b, r.metric) for r in rows] == [
        ("BOIR", "RBII-1", "accuracy"),
        ("BOIR", "RBII-1", "logloss"),
        ("BOIR", "ECF", "accuracy"),
        ("BOIR", "ECF", "logloss"),
        ("ECF", "RBII-1", "accuracy"),
        ("ECF", "RBII-1", "logloss"),
    ]
    for r in rows:  # c = 3
        assert r.p_uncorrected is not None
        assert r.p_corrected == pytest.approx(min(1.0, 3.0 * r.p_uncorrected))
        assert r.n_pairs == 5


def test_pairs_with_boir_airm_and_bonferroni_over_six() -> None:
    base = s1_scores()
    airm = [TrialScore("3", s.trial, "BOIR-AIRM", 100, 99.0 - s.trial, 0.1) for s in base[:5]]
    scores = [TrialScore("3", s.trial, s.method, 100, s.accuracy, s.logloss) for s in base]
    rows = paired_comparisons(scores + airm)
    pairs = list(dict.fromkeys((r.method_a, r.method_b) for r in rows))
    assert pairs == list(PAPER_PAIRS)
    for r in rows:
        assert r.scenario == "3"
        assert r.p_uncorrected is not None
        assert r.p_corrected == pytest.approx(min(1.0, 6.0 * r.p_uncorrected))


def test_only_pairs_with_both_methods_present_and_c_counts_them() -> None:
    scores = scores_for("4", {"BOIR-AIRM": [99, 98, 97, 96], "ECF": [50, 51, 49, 30]})
    rows = paired_comparisons(scores)
    assert {(r.method_a, r.method_b) for r in rows} == {("BOIR-AIRM", "ECF")}
    acc = rows[0]
    assert acc.p_uncorrected is not None
    assert acc.p_corrected == acc.p_uncorrected  # c = 1
    assert paired_comparisons(scores_for("1", {"BOIR": [1, 2, 3]})) == []
    assert paired_comparisons([]) == []


def test_t_test_chosen_when_both_look_normal() -> None:
    scores = scores_for(
        "1",
        {"BOIR": [10, 12, 15, 11, 14], "RBII-1": [8, 9, 11, 10, 10]},
        {"BOIR": [0.5, 0.5, 0.5, 0.5, 0.5], "RBII-1": [0.5, 0.5, 0.5, 0.5, 0.5]},
    )
    acc, ll = paired_comparisons(scores)
    assert (acc.test, acc.metric, acc.method_a, acc.method_b) == ("t", "accuracy", "BOIR", "RBII-1")
    assert acc.statistic == pytest.approx(4.8019604, abs=1e-7)  # by hand, above
    expected = sps.ttest_rel([10, 12, 15, 11, 14], [8, 9, 11, 10, 10])
    assert acc.p_corrected == pytest.approx(float(expected.pvalue))  # c = 1
    # log-loss identical in both: Shapiro undefined -> Wilcoxon; all differences zero
    assert (ll.test, ll.statistic, ll.p_corrected, ll.p_uncorrected) == ("wilcoxon", 0.0, 1.0, 1.0)


def test_wilcoxon_chosen_when_one_method_is_not_normal_minus_3_92() -> None:
    skewed = [0.0] * 15 + [90.0] * 2 + [1.0, 2.0, 3.0]
    above = [v + 1.0 + 0.01 * i for i, v in enumerate(skewed)]  # 20 distinct positive diffs
    scores = scores_for("2", {"BOIR": above, "ECF": skewed, "RBII-1": list(range(20))})
    rows = {(r.method_a, r.method_b, r.metric): r for r in paired_comparisons(scores)}
    r = rows[("BOIR", "ECF", "accuracy")]
    assert r.test == "wilcoxon"
    assert round(r.statistic, 2) == -3.92
    p = 2.0 * sps.norm.cdf(-105.0 / math.sqrt(717.5))
    assert r.p_uncorrected == pytest.approx(p)
    assert r.p_corrected == pytest.approx(3.0 * p)


def test_bonferroni_caps_at_one() -> None:
    # d = 1, -2, 3, 4, -5, 6: p = 0.463 (by hand above); 3 pairs -> 1.39 -> capped to 1
    d = [1.0, -2.0, 3.0, 4.0, -5.0, 6.0]
    base = [50.0] * 6
    scores = scores_for(
        "1",
        {"BOIR": [x + y for x, y in zip(base, d, strict=True)], "RBII-1": base, "ECF": base},
    )
    r = paired_comparisons(scores)[0]
    assert (r.method_a, r.method_b, r.test) == ("BOIR", "RBII-1", "wilcoxon")
    assert r.p_uncorrected == pytest.approx(0.4630, abs=1e-4)
    assert r.p_corrected == 1.0


def test_constant_nonzero_differences_use_wilcoxon_not_infinite_t() -> None:
    a = [10.0, 12.0, 15.0, 11.0, 14.0]  # normal per Shapiro (p = 0.754), as is a + 1
    scores = scores_for("1", {"BOIR": [x + 1.0 for x in a], "ECF": a})
    acc = paired_comparisons(scores)[0]
    # all 5 differences tied at 1: mean 7.5, variance 5*6*11/24 - (5^3 - 5)/48 = 11.25
    assert acc.test == "wilcoxon"
    assert acc.statistic == pytest.approx(-7.5 / math.sqrt(11.25))


def test_differences_equal_up_to_float_noise_use_wilcoxon() -> None:
    a = [0.35, 0.45, 0.61, 0.38, 0.52]  # normal per Shapiro, as is a - 0.23
    b = [round(x - 0.23, 2) for x in a]
    assert len({x - y for x, y in zip(a, b, strict=True)}) > 1  # float noise
    assert shapiro_normal(np.array(a))
    assert shapiro_normal(np.array(b))
    acc = paired_comparisons(scores_for("1", {"BOIR": a, "ECF": b}))[0]
    assert acc.test == "wilcoxon"  # on paper every difference is 0.23
    assert acc.statistic == pytest.approx(-7.5 / math.sqrt(11.25))


def test_building_blocks_reject_unpaired_arrays() -> None:
    with pytest.raises(DataError, match="same length"):
        wilcoxon_z(np.array([1.0]), np.array([1.0, 2.0, 3.0]))
    with pytest.raises(DataError, match="same length"):
        paired_t(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0]))


@pytest.mark.parametrize("n", [1, 2])
def test_tiny_samples_do_not_fail(n: int) -> None:
    scores = scores_for("1", {"BOIR": [90.0, 80.0][:n], "ECF": [50.0, 60.0][:n]})
    acc, ll = paired_comparisons(scores)
    assert acc.test == "wilcoxon"
    # n = 1: T = 0, mean 0.5, variance 0.25 -> Z = -1; n = 2: mean 1.5, variance 1.25
    expected = -1.0 if n == 1 else -1.5 / math.sqrt(1.25)
    assert acc.statistic == pytest.approx(expected)
    assert math.isfinite(acc.p_corrected)
    assert (ll.statistic, ll.p_corrected) == (0.0, 1.0)


def test_mismatched_trials_are_an_error() -> None:
    scores = scores_for("1", {"BOIR": [1, 2, 3]}, trials=[1, 2, 3]) + scores_for(
        "1", {"ECF": [1, 2, 3]}, trials=[1, 2, 4]
    )
    with pytest.raises(DataError, match=r"only in 'BOIR': \[3\], only in 'ECF': \[4\]"):
        paired_comparisons(scores)


def test_pairs_are_matched_by_trial_number_not_order() -> None:
    forward = scores_for("1", {"BOIR": [10, 12, 15, 11, 14]}, trials=[1, 2, 3, 4, 5])
    backward = scores_for("1", {"RBII-1": [10, 10, 11, 9, 8]}, trials=[5, 4, 3, 2, 1])
    (acc, _) = paired_comparisons(list(reversed(forward)) + backward)
    assert acc.statistic == pytest.approx(4.8019604, abs=1e-7)  # same pairs as the t case


@pytest.mark.parametrize("alpha", [0.0, 1.0, -0.1, math.nan, True])
def test_alpha_is_validated(alpha: float) -> None:
    with pytest.raises(ParameterError, match="alpha"):
        paired_comparisons(s1_scores(), alpha=alpha)


def test_alpha_changes_the_test_choice() -> None:
    scores = scores_for("1", {"BOIR": [10, 12, 15, 11, 14], "RBII-1": [8, 9, 11, 10, 10]})
    assert paired_comparisons(scores, alpha=0.05)[0].test == "t"
    assert paired_comparisons(scores, alpha=0.9)[0].test == "wilcoxon"  # 0.754 < 0.9


# --- η² -------------------------------------------------------------------------------------


def test_eta_squared_three_methods_by_hand() -> None:
    scores = scores_for(
        "1",
        {"BOIR": [8, 9, 10], "RBII-1": [2, 3, 4], "ECF": [5, 7, 6]},
        {"BOIR": [1, 1, 1], "RBII-1": [1, 1, 1], "ECF": [1, 1, 1]},
    )
    # means 9, 3, 6; grand mean 6; SS_methods = 3 * (9 + 9 + 0) = 54
    # SS_total = (4 + 9 + 16) + (16 + 9 + 4) + (1 + 1 + 0) = 60; η² = 54 / 60 = 0.9
    # log-loss all equal: SS_total = 0 -> reported as 0.0
    acc, ll = eta_squared(scores)
    assert (acc.scenario, acc.metric) == ("1", "accuracy")
    assert acc.eta_squared == pytest.approx(0.9)
    assert ll == EffectSize("1", "logloss", 0.0)


def test_eta_squared_two_methods_by_hand() -> None:
    scores = scores_for("2", {"BOIR": [90, 80], "ECF": [70, 60]})
    # grand 75; SS_total = 225 + 25 + 25 + 225 = 500; SS_methods = 2 * (100 + 100) = 400
    acc = eta_squared(scores)[0]
    assert (acc.scenario, acc.metric) == ("2", "accuracy")
    assert acc.eta_squared == pytest.approx(0.8)


def test_eta_squared_uses_only_paper_methods() -> None:
    paper = scores_for("3", {"BOIR": [8, 9, 10], "RBII-1": [2, 3, 4], "ECF": [5, 7, 6]})
    extra = scores_for("3", {"ECF-geometric": [100, 0, 50, 7], "Other": [1, 2, 3, 4]})
    assert eta_squared(paper + extra) == eta_squared(paper)  # their trial sets do not matter
    with_airm = paper + scores_for("3", {"BOIR-AIRM": [12, 12, 12]})
    # means 9, 12, 3, 6; grand 7.5; SS_methods = 3 * (2.25 + 20.25 + 20.25 + 2.25) = 135
    # SS_total by cells: BOIR (.25 + 2.25 + 6.25) + AIRM 3 * 20.25
    #   + RBII-1 (30.25 + 20.25 + 12.25) + ECF (6.25 + .25 + 2.25) = 8.75 + 60.75 + 62.75 + 8.75
    #   = 141; η² = 135 / 141
    assert eta_squared(with_airm)[0].eta_squared == pytest.approx(135.0 / 141.0)


def test_eta_squared_skips_scenarios_with_fewer_than_two_paper_methods() -> None:
    scores = scores_for("1", {"BOIR": [1, 2, 3], "ECF-geometric": [4, 5, 6]})
    assert eta_squared(scores) == []
    assert eta_squared([]) == []


def test_eta_squared_needs_the_same_trials() -> None:
    scores = scores_for("1", {"BOIR": [1, 2]}, trials=[1, 2]) + scores_for(
        "1", {"RBII-1": [1, 2]}, trials=[1, 3]
    )
    with pytest.raises(DataError, match="cannot pair"):
        eta_squared(scores)


def test_eta_squared_order() -> None:
    scores = scores_for("10", {"BOIR": [1, 2], "ECF": [3, 4]}) + scores_for(
        "9", {"BOIR": [1, 2], "ECF": [3, 4]}
    )
    assert [(e.scenario, e.metric) for e in eta_squared(scores)] == [
        ("9", "accuracy"),
        ("9", "logloss"),
        ("10", "accuracy"),
        ("10", "logloss"),
    ]


@given(
    st.integers(1, 8).flatmap(
        lambda n: st.integers(2, 4).flatmap(
            lambda k: hnp.arrays(np.float64, (n, k), elements=st.floats(0.0, 100.0))
        )
    )
)
def test_eta_squared_is_between_zero_and_one(x: np.ndarray) -> None:
    methods = PAPER_METHODS[: x.shape[1]]
    scores = [
        TrialScore("1", i + 1, m, 10, float(x[i, j]), float(x[i, j]))
        for i in range(x.shape[0])
        for j, m in enumerate(methods)
    ]
    for effect in eta_squared(scores):
        assert 0.0 <= effect.eta_squared <= 1.0
