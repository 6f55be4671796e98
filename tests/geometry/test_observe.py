"""Tests of boir.geometry.observe: pose + goals (+ fields) → observations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from boir.errors import ParameterError, TrajectoryError
from boir.geometry.fields import GoalFields
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer, observe_pose, observe_trajectory, wrap_deg
from boir.trial import VECTOR_MIN_GOALS, Goal, Observations, StepObservation

GOALS = [Goal("a", 3.0, 0.0), Goal("b", 0.0, 2.0), Goal("c", -1.0, -1.0)]


def test_hand_computed_values() -> None:
    obs = observe_pose(0.0, 0.0, 0.0, GOALS)
    assert isinstance(obs, StepObservation)
    assert obs.angle_deg.tolist() == pytest.approx([0.0, 90.0, 135.0])
    assert obs.euclid_m.tolist() == pytest.approx([3.0, 2.0, math.sqrt(2)])
    assert obs.path_m.tolist() == pytest.approx(obs.euclid_m.tolist())  # no fields: Euclidean
    assert obs.term_deg is not None
    # rot = -0 = 0: term = 180 - |0 - angle|
    assert obs.term_deg.tolist() == pytest.approx([180.0, 90.0, 45.0])
    # facing +y (yaw 90°): goal a is 90° to the right, b straight ahead, c behind-left (135°)
    turned = observe_pose(0.0, 0.0, math.pi / 2, GOALS)
    assert turned.angle_deg.tolist() == pytest.approx([90.0, 0.0, 135.0])
    # rot = -90: 180 - |-90 - 90|, 180 - |-90 - 0|, 180 - |-90 - 135|
    assert turned.term_deg is not None
    assert turned.term_deg.tolist() == pytest.approx([0.0, 90.0, -45.0])


def test_wrap_deg() -> None:
    assert wrap_deg(180.0) == 180.0
    assert wrap_deg(-180.0) == 180.0
    assert wrap_deg(540.0) == 180.0
    assert wrap_deg(-190.0) == 170.0
    assert wrap_deg(0.0) == 0.0


@given(
    x=st.floats(-50, 50),
    y=st.floats(-50, 50),
    yaw=st.floats(-10, 10),
)
def test_angle_is_bearing_in_robot_frame(x: float, y: float, yaw: float) -> None:
    observer = Observer(GOALS)
    angles, path, dists, terms = observer.values(x, y, yaw)
    rot = wrap_deg(-math.degrees(yaw))
    for goal, angle, dist, term in zip(GOALS, angles, dists, terms, strict=True):
        dx, dy = goal.x - x, goal.y - y
        # the goal in base_link: rotate the map-frame offset by -yaw
        xr = math.cos(yaw) * dx + math.sin(yaw) * dy
        yr = -math.sin(yaw) * dx + math.cos(yaw) * dy
        if math.hypot(xr, yr) > 1e-6:
            expected = abs(math.degrees(math.atan2(yr, xr)))
            assert angle == pytest.approx(expected, abs=1e-6)
        assert 0.0 <= angle <= 180.0
        assert dist == pytest.approx(math.hypot(dx, dy))
        assert term == pytest.approx(180.0 - abs(rot - angle))
        assert -180.0 - 1e-9 <= term <= 180.0 + 1e-9
    assert path == dists


def test_trajectory_matches_steps() -> None:
    rng = np.random.default_rng(0)
    poses = np.column_stack(
        [rng.uniform(-5, 5, 50), rng.uniform(-5, 5, 50), rng.uniform(-4, 4, 50)]
    )
    observer = Observer(GOALS)
    traj = observer.trajectory(poses)
    assert isinstance(traj, Observations)
    assert (traj.n_steps, traj.n_goals) == (50, 3)
    for k in (0, 17, 49):
        step = observer.step(*poses[k])
        np.testing.assert_allclose(traj.angle_deg[k], step.angle_deg, atol=1e-9)
        np.testing.assert_allclose(traj.euclid_m[k], step.euclid_m, atol=1e-12)
        assert traj.term_deg is not None
        assert step.term_deg is not None
        np.testing.assert_allclose(traj.term_deg[k], step.term_deg, atol=1e-9)
    same = observe_trajectory(poses, GOALS)
    np.testing.assert_array_equal(same.path_m, traj.path_m)


def test_with_fields() -> None:
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[5:40, 30] = 100  # a wall from the top down to y = 0.5 m
    grid = OccupancyGrid(occ, 0.1)
    goals = [Goal("left", 1.05, 3.05), Goal("right", 5.05, 3.05)]
    fields = GoalFields.build(
        grid, goals, CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)
    )
    observer = Observer(fields=fields)
    assert observer.goals == tuple(goals)
    step = observer.step(2.05, 3.05, 0.0)
    assert step.path_m[0] == pytest.approx(1.0, abs=0.01)
    # to the right goal the path goes round the wall's lower end: longer than the straight line
    assert step.path_m[1] > step.euclid_m[1] + 2.0
    traj = observer.trajectory([[2.05, 3.05, 0.0], [4.0, 1.0, 1.0]])
    np.testing.assert_allclose(traj.path_m[0], step.path_m, rtol=1e-6)
    with pytest.raises(ParameterError, match="fields are for goals"):
        Observer([Goal("x", 1.0, 1.0), Goal("y", 2.0, 2.0)], fields)


@pytest.mark.parametrize("n_goals", [3, VECTOR_MIN_GOALS + 2])
def test_path_lengths_are_the_fields_own_with_a_moved_goal(n_goals: int) -> None:
    # The observer hands the fields its straight-line distances (the fields add them to the
    # stored excess); a goal moved off the inflated zone has its field start elsewhere, so its
    # distance is not the goal's. Both forms (plain loop, numpy over goals) give exactly the
    # fields' own numbers.
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[5:40, 30] = 100
    grid = OccupancyGrid(occ, 0.1)
    moved = Goal("moved", 2.95, 2.05)  # next to the wall, within its inscribed radius
    goals = [moved] + [Goal(f"g{k}", 0.55 + 0.2 * k, 0.35 + 0.1 * k) for k in range(n_goals - 1)]
    with pytest.warns(UserWarning, match="inflated zone"):
        fields = GoalFields.build(
            grid, goals, CostmapParams(inscribed_radius=0.1, inflation_radius=0.3)
        )
    assert fields.snaps_m[0] > 0.05
    observer = Observer(goals, fields)
    assert observer.vectorised == (n_goals >= VECTOR_MIN_GOALS)
    rng = np.random.default_rng(2)
    for x, y, yaw in zip(
        rng.uniform(-0.2, 6.2, 200),
        rng.uniform(-0.2, 4.2, 200),
        rng.uniform(-3, 3, 200),
        strict=True,
    ):
        path = np.asarray(observer.values(float(x), float(y), float(yaw))[1])
        np.testing.assert_array_equal(path, fields.path_m(float(x), float(y)))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_poses(bad: float) -> None:
    observer = Observer(GOALS)
    for pose in ((bad, 0.0, 0.0), (0.0, bad, 0.0), (0.0, 0.0, bad)):
        with pytest.raises(TrajectoryError, match="finite"):
            observer.step(*pose)
    with pytest.raises(TrajectoryError, match="step 1"):
        observer.trajectory([[0.0, 0.0, 0.0], [0.0, bad, 0.0]])


def test_bad_trajectory_shapes_and_setup() -> None:
    observer = Observer(GOALS)
    with pytest.raises(TrajectoryError, match="shape"):
        observer.trajectory([[0.0, 0.0]])
    with pytest.raises(TrajectoryError, match="shape"):
        observer.trajectory(np.zeros((0, 3)))
    with pytest.raises(TrajectoryError, match="numbers"):
        observer.trajectory([["a", "b", "c"]])
    with pytest.raises(ParameterError):
        Observer()
    with pytest.raises(ParameterError, match="at least 2"):
        Observer([Goal("a", 0.0, 0.0)]).trajectory([[1.0, 1.0, 0.0]])


def test_nearest_goal_within_radius_hand_values() -> None:
    from boir.geometry.observe import nearest_goal

    goals = [Goal("a", 0.0, 0.0), Goal("b", 10.0, 0.0), Goal("c", 0.0, 3.0)]
    # distances from (0, 1): a 1, b √101, c 2
    assert nearest_goal(goals, 0.0, 1.0, 4.0) == 0
    assert nearest_goal(goals, 0.0, 1.0, 0.99) is None
    assert nearest_goal(goals, 0.0, 1.0, 1.0) == 0  # the radius itself is within
    assert nearest_goal(goals, 7.0, 0.0, 4.0) == 1  # b at 3 m
    assert nearest_goal(goals, 0.0, 1.5, 4.0) == 0  # a tie (1.5 m each) goes to the lower index
    assert nearest_goal([], 0.0, 0.0, 4.0) is None


def test_every_click_rule_is_the_same_function() -> None:
    # The stream, bag_to_trial and the simulator select a clicked goal with nearest_goal.
    import inspect

    import boir.io.bags.trial as bag_trial
    import boir.sim.operator as operator
    import boir.stream as stream

    for module in (stream, bag_trial, operator):
        assert "nearest_goal(" in inspect.getsource(module), module.__name__
