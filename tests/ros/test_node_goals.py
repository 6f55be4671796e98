"""NodeCore.on_goals: a goal-file YAML document (the ~goals topic) replaces the goal set."""

from __future__ import annotations

import math
import threading

import pytest

from boir.ros.config import NodeConfig
from boir.ros.node import NodeCore
from boir.ros.records import MapIn, PoseIn
from boir.trial import Goal
from tests.builders import Recorder, straight_line

GOALS = (Goal("a", 8.0, 1.0), Goal("b", 8.0, 6.0))


_MAP = MapIn(data=[0] * 100, width=10, height=10, resolution_m=1.0)


def _core(synchronous: bool = True, goals: tuple[Goal, ...] = GOALS) -> tuple[NodeCore, Recorder]:
    log = Recorder()
    core = NodeCore(
        NodeConfig(goals=goals, method="BOIR"),
        observer_factory=straight_line,
        log=log,
        synchronous=synchronous,
    )
    return core, log


def test_a_new_goal_set_replaces_the_old_by_name() -> None:
    core, log = _core()
    try:
        core.on_map(_MAP)
        before = core.on_pose(PoseIn(t_s=0.0, x_m=1.0, y_m=1.0, yaw_rad=0.0))
        assert before is not None
        p_b = before.probabilities[1]
        doc = "frame_id: map\ngoals:\n  - {name: b, x: 8, y: 6}\n  - {name: c, x: 1, y: 8}\n"
        assert core.on_goals(doc, t_s=0.1)
        # c joined with 1/3 (a, b times 2/3), then a left: renormalised over b, c.
        b, c = p_b * 2 / 3, 1 / 3
        belief = core.belief
        assert belief.goal_names == ("b", "c")
        assert belief.probabilities == pytest.approx((b / (b + c), c / (b + c)), abs=1e-12)
        after = core.on_pose(PoseIn(t_s=0.6, x_m=1.0, y_m=2.0, yaw_rad=math.pi / 2))
        assert after is not None
        assert after.goal_names == ("b", "c")
        assert after.most_probable == "c"  # heading straight at c now
        assert {m.goal_name for m in after.markers} == {"b", "c"}
        assert any("added c" in line and "removed a" in line for _, line in log.lines)
    finally:
        core.close()


def test_a_replaced_goal_leaves_before_the_new_one_joins() -> None:
    # As the trial replay does it: with enough goals staying, c's mass is renormalised over
    # a, b first, and d then joins at 1/3 of the new set (a, b scaled by 2/3).
    three = (*GOALS, Goal("c", 1.0, 8.0))
    core, _ = _core(goals=three)
    try:
        core.on_map(_MAP)
        before = core.on_pose(PoseIn(t_s=0.0, x_m=1.0, y_m=1.0, yaw_rad=0.0))
        assert before is not None
        p_a, p_b, _p_c = before.probabilities
        doc = (
            "frame_id: map\ngoals:\n  - {name: a, x: 8, y: 1}\n  - {name: b, x: 8, y: 6}\n"
            "  - {name: d, x: 4, y: 9}\n"
        )
        assert core.on_goals(doc, t_s=0.1)
        belief = core.belief
        assert belief.goal_names == ("a", "b", "d")
        a, b = p_a / (p_a + p_b), p_b / (p_a + p_b)
        assert belief.probabilities == pytest.approx((a * 2 / 3, b * 2 / 3, 1 / 3), abs=1e-12)
    finally:
        core.close()


def test_goals_before_the_map_and_on_the_worker_thread() -> None:
    core, _ = _core(synchronous=False)
    try:
        assert core.on_goals("goals: [{name: a, x: 8, y: 1}, {name: z, x: 2, y: 9}]")
        core.on_map(_MAP)
        assert core.wait_for_map(timeout_s=10.0)
        for _ in range(200):
            if core.goals[-1].name == "z":
                break
            threading.Event().wait(0.01)
        out = core.on_pose(PoseIn(t_s=0.0, x_m=2.0, y_m=2.0, yaw_rad=math.pi / 2))
        assert out is not None
        assert out.goal_names == ("a", "z")
    finally:
        core.close()


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ("goals: [", "not valid YAML"),
        ("goals: [{name: a, x: 1, y: 1}]", "at least"),
        ("frame_id: odom\ngoals: [{name: a, x: 1, y: 1}, {name: b, x: 2, y: 2}]", "frame"),
    ],
)
def test_a_bad_goal_document_is_logged_and_dropped(doc: str, message: str) -> None:
    core, log = _core()
    try:
        core.on_map(_MAP)
        assert not core.on_goals(doc)
        assert core.belief.goal_names == ("a", "b")
        assert any(level == "error" and message in line for level, line in log.lines)
    finally:
        core.close()
