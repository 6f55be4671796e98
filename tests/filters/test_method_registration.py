"""A method registered once, as CONTRIBUTING.md says, is offered by every part of boir."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.filters.config import MethodConfig
from boir.filters.methods import method_names, registered
from boir.fitting.plan import fit
from boir.fitting.sweep import sweep
from boir.ros.config import NodeConfig
from boir.ros.node import NodeCore
from boir.ros.records import MapIn, PoseIn
from boir.scoring.evaluation import evaluate
from boir.stream import StreamingRecognizer
from tests.builders import (
    TOY_NAME,
    TWO_GOALS,
    Nearest,
    NearestParams,
    heading_trial,
    nearest_log_beliefs,
    nearest_row,
    straight_line,
    toy_method,
)


def test_a_toy_method_is_evaluated_streamed_run_by_the_node_fitted_and_swept() -> None:
    trials = [heading_trial(k, n_goals=2) for k in (1, 2, 3)]
    with registered(toy_method()):
        # Evaluated: the function form's beliefs, under the toy's name.
        config = MethodConfig({TOY_NAME: {"length_scale_m": 1.0}})
        result = evaluate(trials, [TOY_NAME], config=config)
        np.testing.assert_array_equal(
            result.traces[("t", 1, TOY_NAME)].log_belief,
            nearest_log_beliefs(trials[0], NearestParams(length_scale_m=1.0)),
        )
        # Streamed: the class form, with its parameters by name.
        stream = StreamingRecognizer(
            straight_line(None, TWO_GOALS),
            TWO_GOALS,
            method=TOY_NAME,
            params={"length_scale_m": 0.5},
        )
        distances = [1.0, math.hypot(4.0, 5.0)]
        belief = stream.update(4.0, 0.0, 0.0, 0.0)
        assert belief.probabilities == pytest.approx(np.exp(nearest_row(distances, 0.5)))
        # Run by the node core, with its defaults (no node parameter is the toy's).
        core = NodeCore(
            NodeConfig(goals=TWO_GOALS, method=TOY_NAME),
            observer_factory=straight_line,
            synchronous=True,
        )
        try:
            core.on_map(MapIn(data=[0] * 100, width=10, height=10, resolution_m=1.0))
            out = core.on_pose(PoseIn(t_s=0.0, x_m=4.0, y_m=0.0, yaw_rad=0.0))
            assert isinstance(core.stream.recognizer, Nearest)
        finally:
            core.close()
        assert out is not None
        assert out.most_probable == "a"
        assert out.probabilities == pytest.approx(np.exp(nearest_row(distances, 2.0)))
        # Fitted, without a batched kernel: through its function form.
        [fitted] = fit(trials, [TOY_NAME], starts=2)
        assert list(fitted.values) == ["length_scale_m"]
        assert fitted.objective < fitted.default_objective
        refit = evaluate(trials, [TOY_NAME], config=MethodConfig({TOY_NAME: fitted.params}))
        mean_logloss = float(np.mean([s.logloss for s in refit.scores]))
        assert fitted.objective == pytest.approx(mean_logloss, rel=1e-9)
        # Swept: each setting's mean log-loss is evaluate's.
        rows = sweep(trials, TOY_NAME, {"length_scale_m": [0.5, 4.0]})
        for row in rows:
            scores = evaluate(trials, [TOY_NAME], config=MethodConfig({TOY_NAME: row.point})).scores
            assert row.logloss == pytest.approx(np.mean([s.logloss for s in scores]), rel=1e-12)
        assert [r.point["length_scale_m"] for r in rows] == [0.5, 4.0]
    assert TOY_NAME not in method_names()
