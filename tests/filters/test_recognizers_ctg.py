"""CTG and BOIR-CTG: hand-computed steps (2 and 3 goals), class against function form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.filters.methods import make_recognizer, method_names
from boir.filters.models import progress_log_likelihood, progress_m
from boir.filters.recognizers import (
    BOIRCTG,
    CTG,
    BOIRCTGParams,
    CTGParams,
    TimeBasedParams,
    boir_ctg_log_beliefs,
    ctg_log_beliefs,
    run,
)
from boir.trial import Observations, StepObservation, Trial
from tests.builders import toy_observations

METHOD_NAMES = method_names()


def _obs(angle: list[float], path: list[float]) -> StepObservation:
    return StepObservation(
        angle_deg=np.array(angle, dtype=float),
        path_m=np.array(path, dtype=float),
        euclid_m=np.nan_to_num(np.array(path, dtype=float), posinf=99.0),
    )


def test_registered_with_the_issue_defaults() -> None:
    assert "CTG" in METHOD_NAMES
    assert "BOIR-CTG" in METHOD_NAMES
    ctg = make_recognizer("CTG")
    assert ctg.name == "CTG"
    assert isinstance(ctg, CTG)
    assert (ctg.params.progress_rate_per_m, ctg.params.switch_probability) == (3.87, 0.25)
    both = make_recognizer("BOIR-CTG")
    assert isinstance(both, BOIRCTG)
    p = both.params
    assert (p.weight_angle, p.weight_path, p.angle_max_deg, p.path_max_m) == (
        0.668,
        0.640,
        180.0,
        25.0,
    )
    assert (p.progress_rate_per_m, p.switch_probability) == (2.76, 0.374)


def test_progress_by_hand() -> None:
    path = [[5.0, 4.0, math.inf], [4.0, 4.5, 3.0], [2.5, math.inf, 2.0]]
    got = progress_m(path)
    assert got.tolist() == [[0.0, 0.0, -math.inf], [1.0, -0.5, 0.0], [1.5, -math.inf, 1.0]]
    assert progress_log_likelihood(path, rate_per_m=2.0)[1].tolist() == [2.0, -1.0, 0.0]


def test_ctg_two_goals_by_hand() -> None:
    ctg = CTG(CTGParams(progress_rate_per_m=2.0, switch_probability=0.2))
    ctg.reset(2)
    # Step 0: no progress yet, the belief stays uniform.
    assert ctg.step(_obs([0, 0], [5.0, 5.0])).tolist() == pytest.approx([0.5, 0.5])
    # Step 1: 1 m towards a, 0.5 m away from b: likelihoods e^2, e^-1 on a uniform prediction.
    p_a = math.exp(2.0) / (math.exp(2.0) + math.exp(-1.0))
    assert p_a == pytest.approx(0.952574, abs=1e-6)
    assert ctg.step(_obs([0, 0], [4.0, 5.5]))[0] == pytest.approx(p_a, abs=1e-12)
    # Step 2: 0.5 m towards b; predicted a = 0.8 p_a + 0.2 (1 - p_a).
    pred_a = 0.8 * p_a + 0.2 * (1.0 - p_a)
    post_a = pred_a / (pred_a + (1.0 - pred_a) * math.exp(1.0))
    assert post_a == pytest.approx(0.55405, abs=1e-4)
    belief = ctg.step(_obs([0, 0], [4.0, 5.0]))
    assert belief[0] == pytest.approx(post_a, abs=1e-12)
    assert belief.sum() == pytest.approx(1.0, abs=1e-12)


def test_ctg_three_goals_by_hand() -> None:
    ctg = CTG(CTGParams(progress_rate_per_m=1.0, switch_probability=0.3))
    ctg.reset(3)
    ctg.step(_obs([0, 0, 0], [3.0, 4.0, 5.0]))
    belief = ctg.step(_obs([90, 0, 10], [2.0, 4.5, 5.0]))  # angles play no part in CTG
    weights = [math.e, math.exp(-0.5), 1.0]  # sum 4.324813
    assert belief.tolist() == pytest.approx([w / sum(weights) for w in weights], abs=1e-12)
    assert belief.tolist() == pytest.approx([0.628532, 0.140244, 0.231224], abs=1e-6)
    # Step 2: no progress anywhere; prediction with stay 0.7, move 0.15 to each other goal.
    b = belief.tolist()
    predicted = [0.7 * b[j] + 0.15 * (1.0 - b[j]) for j in range(3)]
    assert ctg.step(_obs([0, 0, 0], [2.0, 4.5, 5.0])).tolist() == pytest.approx(
        predicted, abs=1e-12
    )


def _boir_ctg(
    n_goals: int, weight: float, path_max_m: float, progress_rate_per_m: float, switch: float
) -> BOIRCTG:
    """A reset BOIR-CTG with both weights ``weight`` and angles up to 180°."""
    params = BOIRCTGParams(
        weight_angle=weight,
        weight_path=weight,
        angle_max_deg=180.0,
        path_max_m=path_max_m,
        progress_rate_per_m=progress_rate_per_m,
        switch_probability=switch,
    )
    rec = BOIRCTG(params)
    rec.reset(n_goals)
    return rec


def test_boir_ctg_two_goals_by_hand() -> None:
    rec = _boir_ctg(2, weight=0.5, path_max_m=25.0, progress_rate_per_m=1.0, switch=0.2)
    # Step 0: BOIR's terms only: a = -(0/180)/0.5 - (5/25)/0.5 = -0.4, b = -1 - 0.8 = -1.8.
    p0 = 1.0 / (1.0 + math.exp(-1.4))
    assert p0 == pytest.approx(0.802184, abs=1e-6)
    assert rec.step(_obs([0, 90], [5.0, 10.0]))[0] == pytest.approx(p0, abs=1e-12)
    # Step 1: a = -(4/25)/0.5 + 1 m of progress = 0.68, b = -1.8 + 0.
    pred_a = 0.8 * p0 + 0.2 * (1.0 - p0)
    wa, wb = pred_a * math.exp(0.68), (1.0 - pred_a) * math.exp(-1.8)
    assert wa / (wa + wb) == pytest.approx(0.962304, abs=1e-5)
    assert rec.step(_obs([0, 90], [4.0, 10.0]))[0] == pytest.approx(wa / (wa + wb), abs=1e-12)


def test_boir_ctg_three_goals_by_hand() -> None:
    rec = _boir_ctg(3, weight=1.0, path_max_m=10.0, progress_rate_per_m=0.5, switch=0.0)
    rec.step(_obs([0, 0, 0], [5.0, 5.0, 5.0]))  # equal evidence: uniform
    belief = rec.step(_obs([0, 90, 180], [4.0, 6.0, 5.0]))
    # log L: a = -0 - 0.4 + 0.5, b = -0.5 - 0.6 - 0.5, c = -1 - 0.5 + 0
    logs = [0.1, -1.6, -1.5]
    total = sum(math.exp(v) for v in logs)
    assert belief.tolist() == pytest.approx([math.exp(v) / total for v in logs], abs=1e-12)


def test_unreachable_goal_has_zero_probability() -> None:
    ctg = CTG()
    ctg.reset(2)
    ctg.step(_obs([0, 0], [5.0, 5.0]))
    belief = ctg.step(_obs([0, 0], [4.0, math.inf]))
    assert belief.tolist() == [1.0, 0.0]
    # Reachable again: no progress counted from infinity, the transition brings mass back.
    belief = ctg.step(_obs([0, 0], [4.0, 3.0]))
    assert 0.0 < belief[1] < 0.5


def _trial(n_goals: int) -> Trial:
    obs = Observations(**toy_observations(40, n_goals, 3))
    return Trial(
        "9",
        1,
        tuple("abcde"[:n_goals]),
        np.cumsum(np.linspace(0.1, 0.9, 40)),
        obs,
        truth_sequence=(0,),
    )


@pytest.mark.parametrize("n_goals", [2, 3, 5])
@pytest.mark.parametrize("timed", [False, True])
def test_class_form_and_function_form_agree(n_goals: int, timed: bool) -> None:
    trial = _trial(n_goals)
    timing = TimeBasedParams(switch_rate_per_s=0.7, evidence_time_s=0.4) if timed else None
    for cls, function in ((CTG, ctg_log_beliefs), (BOIRCTG, boir_ctg_log_beliefs)):
        trace = run(cls(timing=timing), trial)
        expected = function(trial.observations, time_s=trial.time_s, timing=timing)
        np.testing.assert_allclose(trace.log_belief, expected, atol=1e-12)


def test_parameters_are_validated() -> None:
    with pytest.raises(ParameterError, match="progress_rate_per_m"):
        CTGParams(progress_rate_per_m=-1.0)
    with pytest.raises(ParameterError, match="switch_probability"):
        CTGParams(switch_probability=1.5)
    with pytest.raises(ParameterError, match="weight_angle"):
        BOIRCTGParams(weight_angle=0.0)
    with pytest.raises(ParameterError, match="progress_rate_per_m"):
        BOIRCTGParams(progress_rate_per_m=math.nan)
