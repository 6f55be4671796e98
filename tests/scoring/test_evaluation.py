"""The evaluation pipeline: which methods run where, parameters per scenario, Bonferroni's
family, and a clear error instead of an infinite log-loss."""

from __future__ import annotations

import numpy as np
import pytest

from boir.errors import DataError, ParameterError
from boir.filters.params import RBII1Params
from boir.filters.recognizers import RBII1
from boir.scoring.evaluation import MethodConfig, check_methods, evaluate, methods_for_trial
from boir.scoring.metrics import TrialScore
from boir.scoring.stats import paired_comparisons
from boir.trial import Click, Observations, Trial
from tests.builders import toy_observations


def _trials(scenario: str, n: int, clicks: bool, seed: int = 0) -> list[Trial]:
    out = []
    for k in range(1, n + 1):
        obs = Observations(**toy_observations(15, 3, seed=seed + k))
        out.append(
            Trial(
                scenario,
                k,
                ("a", "b", "c"),
                np.arange(15, dtype=np.float64),
                obs,
                truth_sequence=(0, 1),
                change_steps=(7,),
                clicks=(Click(0, 0), Click(7, 1)) if clicks else (),
            )
        )
    return out


def test_boir_airm_runs_only_with_clicks_and_ecf_needs_term() -> None:
    with_clicks, without = _trials("3", 1, True)[0], _trials("1", 1, False)[0]
    assert methods_for_trial(with_clicks, ["BOIR", "BOIR-AIRM"]) == ["BOIR", "BOIR-AIRM"]
    assert methods_for_trial(without, ["BOIR", "BOIR-AIRM"]) == ["BOIR"]
    no_term = Trial(
        "1",
        1,
        ("a", "b"),
        np.zeros(1),
        Observations(np.zeros((1, 2)), np.ones((1, 2)), np.ones((1, 2))),
        (0,),
    )
    assert methods_for_trial(no_term, ["ECF", "ECF-geometric"]) == ["ECF-geometric"]


def test_rbii1_uses_the_paper_rate_per_scenario() -> None:
    # The authors' per-scenario rates are the paper config's (reproduce, replay) ...
    cfg = MethodConfig.paper()
    rec = cfg.recognizer("RBII-1", "3")
    assert isinstance(rec, RBII1)
    assert rec.rate_per_m == 10.0
    assert cfg.rbii1_rate("4") == 9.0
    assert cfg.rbii1_rate("S-custom") == 5.5
    assert MethodConfig({"RBII-1": RBII1Params(rate_per_m=2.0)}).rbii1_rate("3") == 2.0


def test_a_scenario_name_alone_does_not_pick_the_paper_rate() -> None:
    # ... never the default's: a simulated scenario called "3" gets the one default rate.
    cfg = MethodConfig()
    assert [cfg.rbii1_rate(s) for s in ("1", "2", "3", "4", "x")] == [5.5] * 5
    rec = cfg.recognizer("RBII-1", "3")
    assert isinstance(rec, RBII1)
    assert rec.rate_per_m == 5.5


def test_check_methods() -> None:
    assert check_methods(["ECF", "BOIR", "ECF"]) == ("ECF", "BOIR")
    with pytest.raises(ParameterError, match="unknown method 'X'"):
        check_methods(["BOIR", "X"])
    with pytest.raises(ParameterError, match="at least one"):
        check_methods([])


def test_bonferroni_family_does_not_depend_on_the_methods_run() -> None:
    trials = _trials("1", 8, False) + _trials("3", 8, True, seed=50)
    full = evaluate(trials)
    subset = evaluate(trials, methods=("BOIR", "ECF"))
    by_key = {(r.scenario, r.method_a, r.method_b, r.metric): r for r in full.table2}
    assert subset.table2
    for row in subset.table2:
        assert row.p_corrected == pytest.approx(
            by_key[(row.scenario, row.method_a, row.method_b, row.metric)].p_corrected
        )
    # c = 3 without clicks, 6 with them: p_corrected = min(1, c * p)
    for row in full.table2:
        c = 6 if row.scenario == "3" else 3
        assert row.p_uncorrected is not None
        assert row.p_corrected == pytest.approx(min(1.0, c * row.p_uncorrected))


def test_stats_family_must_cover_the_pairs() -> None:
    scores = [
        TrialScore("1", t, m, 10, 50.0 + t * (m == "BOIR"), 0.5 + 0.01 * t)
        for t in range(1, 6)
        for m in ("BOIR", "ECF")
    ]
    assert paired_comparisons(scores, comparisons={"1": 3})[0].p_corrected == pytest.approx(
        min(1.0, 3 * paired_comparisons(scores)[0].p_corrected)
    )
    with pytest.raises(ParameterError, match="comparisons"):
        paired_comparisons(scores, comparisons={"1": 0})


def test_a_true_goal_with_probability_zero_is_a_clear_error() -> None:
    obs = toy_observations(5, 2, seed=3)
    obs["path_m"][2, 0] = np.inf  # the true goal is unreachable at step 2: BOIR gives it P = 0
    trial = Trial("2", 4, ("a", "b"), np.arange(5, dtype=np.float64), Observations(**obs), (0,))
    with pytest.raises(
        DataError,
        match=r"scenario 2 trial 4, method BOIR: the true goal 'a' "
        r"has probability 0 at step 2",
    ):
        evaluate([trial], methods=("BOIR",))
    assert evaluate([trial], methods=("RBII-1",)).scores[0].n_steps == 5


def test_scenario_by_scenario_then_summarized_is_the_whole_evaluation() -> None:
    from boir.scoring.evaluation import TrialResults, evaluate_trials, summarize

    by_scenario = [_trials("1", 4, False), _trials("3", 4, True, seed=10)]
    whole = evaluate([t for part in by_scenario for t in part])
    cfg = MethodConfig()
    parts = [evaluate_trials(trials, config=cfg) for trials in by_scenario]
    joined = summarize(TrialResults.join(parts))
    assert joined.scores == whole.scores
    assert joined.table1 == whole.table1
    assert joined.table2 == whole.table2
    assert joined.effect_sizes == whole.effect_sizes
    assert joined.segments == whole.segments
    assert list(joined.traces) == list(whole.traces)
    for key, trace in whole.traces.items():
        assert np.array_equal(joined.traces[key].log_belief, trace.log_belief)
    assert parts[1].with_clicks == {"3"}  # scenario 3 has clicks: BOIR-AIRM ran there only
    with pytest.raises(ParameterError, match="two parts"):
        TrialResults.join([parts[0], parts[0]])
