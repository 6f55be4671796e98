"""Earliness and steadiness: settle fractions of segments by hand, bad input, and the reference
figures on the authors' trials."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.scoring.evaluation import MethodConfig, evaluate
from boir.scoring.metrics import earliness, settle_segments, switches
from tests.builders import SHARED

AUTHORS = SHARED / "erl" / "data_collection"


def test_settle_fraction_by_hand_with_irregular_times_and_a_one_step_segment() -> None:
    # truth 0 | 1 | 0 0 0 at t = 0, 1, 3, 4, 7 (median period 1.5 s)
    # estimate 1 | 1 | 1 0 0: segment 1 never right, 2 right at once, 3 settles at step 3.
    segs = settle_segments([1, 1, 1, 0, 0], [0, 1, 0, 0, 0], [0.0, 1.0, 3.0, 4.0, 7.0])
    assert [(s.segment, s.goal, s.start_step, s.end_step) for s in segs] == [
        (1, 0, 0, 0),
        (2, 1, 1, 1),  # a one-step segment: it ends where the next begins (t = 3)
        (3, 0, 2, 4),
    ]
    assert [s.duration_s for s in segs] == [1.0, 2.0, 7.0 + 1.5 - 3.0]
    assert [s.settled for s in segs] == [False, True, True]
    assert segs[0].settle_fraction == 1.0
    assert segs[0].settle_s == 1.0
    assert segs[1].settle_fraction == 0.0
    assert segs[2].settle_s == 1.0  # t[3] - t[2]
    assert segs[2].settle_fraction == pytest.approx(1.0 / 5.5)
    assert earliness(segs) == pytest.approx((1.0 + 0.0 + 1.0 / 5.5) / 3)
    assert switches([1, 1, 1, 0, 0]) == 1


def test_settle_needs_the_true_goal_to_the_segment_end_and_ties_go_to_the_lowest_index() -> None:
    # Right at step 0, wrong at 1, right again from 2: the settle step is 2, not 0.
    (seg,) = settle_segments([0, 1, 0, 0], [0, 0, 0, 0], [0.0, 1.0, 2.0, 3.0])
    assert seg.settle_s == 2.0
    assert seg.settle_fraction == pytest.approx(2.0 / 4.0)
    # Ties: P = (0.5, 0.5) is goal 0 (as accuracy): wrong for truth 1 at the last step.
    log_belief = np.log([[0.2, 0.8], [0.5, 0.5]])
    estimate = np.argmax(log_belief, axis=1)
    (tied,) = settle_segments(estimate, [1, 1], [0.0, 1.0])
    assert not tied.settled
    assert tied.settle_fraction == 1.0
    (right,) = settle_segments(estimate, [0, 0], [0.0, 1.0])
    assert right.settled
    assert right.settle_fraction == 0.5


def test_single_step_trial_and_bad_input() -> None:
    (seg,) = settle_segments([0], [0], [5.0])
    assert (seg.duration_s, seg.settle_fraction, seg.settled) == (0.0, 0.0, True)
    (wrong,) = settle_segments([1], [0], [5.0])
    assert wrong.settle_fraction == 1.0
    with pytest.raises(Exception, match="non-decreasing"):
        settle_segments([0, 0], [0, 0], [1.0, 0.0])
    with pytest.raises(Exception, match="one length"):
        settle_segments([0, 0], [0], [0.0, 1.0])


@pytest.mark.skipif(not AUTHORS.is_dir(), reason="../shared/erl is not here")
def test_earliness_reference_figures_on_the_authors_trials() -> None:
    from boir.io.erl import read_recordings

    result = evaluate(read_recordings(AUTHORS), config=MethodConfig.paper(), ci_resamples=None)
    mean = {(r.scenario, r.method): r.earliness_mean for r in result.table1}
    expected = {
        "BOIR": (0.149, 0.060, 0.376, 0.325),
        "RBII-1": (0.356, 0.841, 0.377, 0.647),
        "ECF": (0.111, 0.474, 0.594, 0.405),
        "ECF-geometric": (0.111, 0.474, 0.347, 0.300),
    }
    for method, values in expected.items():
        for scenario, value in zip("1234", values, strict=True):
            assert mean[(scenario, method)] == pytest.approx(value, abs=0.01), (method, scenario)
    assert mean[("3", "BOIR-AIRM")] == pytest.approx(0.229, abs=0.01)
    assert mean[("4", "BOIR-AIRM")] == pytest.approx(0.031, abs=0.01)
    flips = {r.scenario: r.switches_mean for r in result.table1 if r.method == "BOIR"}
    for scenario, value in zip("1234", (1.0, 0.6, 3.8, 2.0), strict=True):
        assert flips[scenario] == pytest.approx(value, abs=0.05)
    assert all(math.isfinite(s.earliness or 0.0) for s in result.scores)
