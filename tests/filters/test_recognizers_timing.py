"""Time-based transitions and evidence: the formula by hand, and beliefs that do not depend
on how often poses arrive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.filters.methods import make_recognizer
from boir.filters.models import time_based_switch_probability
from boir.filters.recognizers import (
    BOIR,
    RBII1,
    BOIRParams,
    TimeBasedParams,
    boir_log_beliefs,
)
from boir.stream import StreamingRecognizer
from boir.trial import Goal, Observations, StepObservation
from tests.builders import straight_line


def test_switch_probability_by_hand() -> None:
    # (1 - 1/2)(1 - exp(-ln 2 * 1)) = 0.5 * 0.5
    assert time_based_switch_probability(2, 1.0, switch_rate_per_s=math.log(2)) == pytest.approx(
        0.25, abs=1e-15
    )
    # (1 - 1/4)(1 - exp(-0.5 * 2)) = 0.75 * 0.632121
    assert time_based_switch_probability(4, 2.0, switch_rate_per_s=0.5) == pytest.approx(
        0.75 * (1.0 - math.exp(-1.0)), abs=1e-15
    )
    assert time_based_switch_probability(3, 0.0, switch_rate_per_s=5.0) == 0.0
    with pytest.raises(ParameterError, match="dt_s"):
        time_based_switch_probability(3, -1.0, switch_rate_per_s=1.0)
    with pytest.raises(ParameterError, match="switch_rate_per_s"):
        TimeBasedParams(switch_rate_per_s=-1.0)
    with pytest.raises(ParameterError, match="evidence_time_s"):
        TimeBasedParams(evidence_time_s=0.0)


def test_transition_composes_over_time() -> None:
    # Two steps of dt predict the same as one step of 2 dt (the prior is kept: no evidence).
    n, h = 3, 0.8
    d1 = time_based_switch_probability(n, 0.5, switch_rate_per_s=h)
    d2 = time_based_switch_probability(n, 1.0, switch_rate_per_s=h)
    stay1, move1 = 1 - d1, d1 / (n - 1)
    two = stay1 * stay1 + (n - 1) * move1 * move1  # P(same goal after two steps)
    assert two == pytest.approx(1 - d2, abs=1e-12)


def test_boir_step_by_hand() -> None:
    timing = TimeBasedParams(switch_rate_per_s=math.log(2.0), evidence_time_s=0.5)
    boir = BOIR(BOIRParams(), timing=timing)
    boir.reset(2)
    obs = StepObservation(
        angle_deg=np.array([0.0, 90.0]), path_m=np.array([5.0, 5.0]), euclid_m=np.zeros(2)
    )
    # First step: dt = 0, no evidence, no switch: uniform.
    assert boir.step(obs, time_s=3.0).tolist() == pytest.approx([0.5, 0.5])
    # Second step after 1 s: half the step's transition (Δ over 0.5 s = 0.5 (1 - 2^-0.5)) on
    # each side of the update; the evidence (the same at both ends) weighted by 1 / 0.5.
    half = 0.5 * (1.0 - 2.0**-0.5)
    p_b = 1.0 / (1.0 + math.exp(2.0 * 0.5 / 0.6))
    p_b = (1.0 - half) * p_b + half * (1.0 - p_b)
    assert boir.step(obs, time_s=4.0)[1] == pytest.approx(p_b, abs=1e-12)
    # Third step after 0.5 s, from a new observation: the mean of both ends' log L.
    obs2 = StepObservation(
        angle_deg=np.array([0.0, 0.0]), path_m=np.array([5.0, 5.0]), euclid_m=np.zeros(2)
    )
    quarter = 0.5 * (1.0 - 2.0**-0.25)
    p = (1.0 - quarter) * p_b + quarter * (1.0 - p_b)
    # b: the mean of its log L at both ends (-0.5/0.6 then 0, relative to a), weight 1.
    odds = p / (1.0 - p) * math.exp(0.5 * (-0.5 / 0.6 + 0.0) * 1.0)
    p = odds / (1.0 + odds)
    p = (1.0 - quarter) * p + quarter * (1.0 - p)
    assert boir.step(obs2, time_s=4.5)[1] == pytest.approx(p, abs=1e-12)
    with pytest.raises(ParameterError, match="time_s"):
        boir.step(obs)
    with pytest.raises(ParameterError, match="earlier"):
        boir.step(obs, time_s=3.5)


def test_per_step_stays_the_default() -> None:
    obs = Observations(
        angle_deg=np.array([[0.0, 90.0]] * 3),
        path_m=np.array([[5.0, 6.0]] * 3),
        euclid_m=np.array([[5.0, 6.0]] * 3),
    )
    per_step = boir_log_beliefs(obs)
    assert per_step[0, 0] > math.log(0.5)  # the first step counts, as in the paper
    timed = boir_log_beliefs(obs, time_s=np.array([0.0, 0.5, 1.0]), timing=TimeBasedParams())
    assert timed[0].tolist() == pytest.approx([math.log(0.5)] * 2)
    assert not np.allclose(per_step, timed)


_GOALS = (Goal("a", 14.0, 5.0), Goal("b", 14.0, -5.0), Goal("c", -4.0, 8.0))


def _pose(t_s: float) -> tuple[float, float, float]:
    """A smooth drive: forward at 0.5 m/s, weaving towards a, then b, then a again."""
    w = 2.0 * math.pi / 24.0
    x, y = 0.5 * t_s, 2.5 * math.sin(w * t_s)
    yaw = math.atan2(2.5 * w * math.cos(w * t_s), 0.5)
    return x, y, yaw


_observe = straight_line(None, _GOALS)


def _beliefs(method: str, rate_hz: int, timing: TimeBasedParams | None) -> dict[int, np.ndarray]:
    stream = StreamingRecognizer(_observe, _GOALS, method=method, timing=timing)
    out = {}
    n = 20 * rate_hz
    for i in range(n + 1):
        t = i / rate_hz
        belief = stream.update(*_pose(t), t)
        if i % rate_hz == 0:
            out[i // rate_hz] = belief.probabilities
    return out


@pytest.mark.parametrize(
    ("method", "rates_hz"),
    [
        ("BOIR", (1, 4, 20)),
        ("CTG", (1, 4, 20)),
        ("BOIR-CTG", (1, 4, 20)),
        # RBII-1's distance rate (5.5 per metre) moves the belief by several nats per second
        # of this drive: 1 s steps are too coarse for it (0.03 off), 4 Hz is not (0.005).
        ("RBII-1", (4, 20)),
    ],
)
def test_rate_invariance(method: str, rates_hz: tuple[int, ...]) -> None:
    """One continuous drive streamed at 1, 4, 20 and 100 Hz: beliefs at whole seconds agree
    within 0.02 with time-based transitions and evidence."""
    timing = TimeBasedParams(switch_rate_per_s=0.1, evidence_time_s=2.0)
    runs = {hz: _beliefs(method, hz, timing) for hz in (*rates_hz, 100)}
    worst = max(
        float(np.max(np.abs(runs[hz][t] - runs[100][t]))) for hz in rates_hz for t in runs[100]
    )
    assert worst < 0.02, worst
    # The drive changes its mind: the belief is not stuck on one goal.
    leaders = {int(np.argmax(b)) for b in runs[100].values()}
    assert len(leaders) >= 2


def test_per_step_transition_depends_on_the_rate() -> None:
    """Without the option the same drive gives different beliefs at different rates (the
    problem the option solves), so the invariance test can fail."""
    runs = {hz: _beliefs("BOIR", hz, None) for hz in (1, 20)}
    worst = max(float(np.max(np.abs(runs[1][t] - runs[20][t]))) for t in runs[20])
    assert worst > 0.05


def test_timing_is_for_filtered_methods_only() -> None:
    with pytest.raises(ParameterError, match="memoryless"):
        StreamingRecognizer(_observe, _GOALS, method="ECF-geometric", timing=TimeBasedParams())
    rec = make_recognizer("RBII-1", timing=TimeBasedParams())
    assert isinstance(rec, RBII1)
    assert rec.timing == TimeBasedParams()


def test_method_config_carries_timing() -> None:
    from boir.scoring.evaluation import MethodConfig, evaluate
    from boir.trial import Trial

    timing = TimeBasedParams(switch_rate_per_s=0.5, evidence_time_s=1.0)
    config = MethodConfig(timing=timing)
    assert MethodConfig.from_dict(config.to_dict()) == config
    assert "timing" not in MethodConfig().to_dict()
    obs = Observations(
        angle_deg=np.array([[10.0, 90.0], [20.0, 80.0], [5.0, 100.0]]),
        path_m=np.array([[4.0, 6.0], [3.5, 6.0], [3.0, 6.5]]),
        euclid_m=np.array([[4.0, 6.0], [3.5, 6.0], [3.0, 6.5]]),
    )
    trial = Trial("x", 1, ("a", "b"), np.array([0.0, 0.4, 1.5]), obs, truth_sequence=(0,))
    timed = evaluate([trial], ("BOIR", "ECF-geometric"), config=config)
    plain = evaluate([trial], ("BOIR", "ECF-geometric"))
    expected = boir_log_beliefs(obs, time_s=trial.time_s, timing=timing)
    np.testing.assert_allclose(timed.traces[("x", 1, "BOIR")].log_belief, expected, atol=1e-12)
    assert not np.allclose(expected, plain.traces[("x", 1, "BOIR")].log_belief)
    # Memoryless methods ignore the option.
    np.testing.assert_array_equal(
        timed.traces[("x", 1, "ECF-geometric")].log_belief,
        plain.traces[("x", 1, "ECF-geometric")].log_belief,
    )


@pytest.mark.parametrize("method", ["BOIR", "BOIR-AIRM", "RBII-1"])
def test_class_and_function_forms_agree_with_timing(method: str) -> None:
    from boir.filters.methods import get_method
    from boir.filters.recognizers import rbii1_log_beliefs, run
    from boir.trial import Click, Trial
    from tests.builders import toy_observations

    obs = Observations(**toy_observations(30, 3, 5))
    trial = Trial(
        "x",
        1,
        ("a", "b", "c"),
        np.cumsum(np.linspace(0.05, 1.2, 30)),
        obs,
        truth_sequence=(0,),
        clicks=(Click(3, 1), Click(15, 2)),
    )
    timing = TimeBasedParams(switch_rate_per_s=0.3, evidence_time_s=0.5)
    trace = run(get_method(method).recognizer(timing=timing), trial)
    p = get_method(method).params()
    if method == "RBII-1":
        expected = rbii1_log_beliefs(obs, time_s=trial.time_s, timing=timing)
    elif method == "BOIR":
        expected = boir_log_beliefs(obs, time_s=trial.time_s, timing=timing)
    else:
        expected = boir_log_beliefs(
            obs,
            trial.click_goal_per_step,
            params=p.boir,  # type: ignore[attr-defined]
            airm=p.airm,  # type: ignore[attr-defined]
            time_s=trial.time_s,
            timing=timing,
        )
    np.testing.assert_allclose(trace.log_belief, expected, atol=1e-12)
